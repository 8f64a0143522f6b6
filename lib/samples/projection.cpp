#include "samples/projection.h"

#include <optional>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "base/parallel.h"

namespace relume::samples {

using projection::Outcome;

namespace {

struct Bilinear {
    int x0, y0;
    float fx, fy;
};

bool bilinearAt(const Eigen::Vector2d& pixel, int width, int height, Bilinear& b) {
    // A thousandth of a pixel of slack: a vertex on the frame's first or last pixel centre (an RTI
    // relief's border) must not be lost to rounding in its projection.
    constexpr double slack = 1e-3;
    if (!(pixel.x() >= -slack && pixel.y() >= -slack && pixel.x() <= width - 1 + slack &&
          pixel.y() <= height - 1 + slack))
        return false;
    const double px = std::clamp(pixel.x(), 0.0, width - 1.0), py = std::clamp(pixel.y(), 0.0, height - 1.0);
    b.x0 = std::min(static_cast<int>(px), width - 2);
    b.y0 = std::min(static_cast<int>(py), height - 2);
    b.fx = static_cast<float>(px - b.x0);
    b.fy = static_cast<float>(py - b.y0);
    return true;
}

// The four pixels that the bilinear sample reads must show this surface, not background (a
// silhouette) or a nearer surface (an occlusion edge): otherwise the sample mixes in colours of
// something else. Checked in the depth map, at the taps' offsets from the vertex's projection.
bool tapsOnSameSurface(const raster::CameraDepthMap& depth, const Eigen::Vector3f& camPoint,
                       const Eigen::Vector2d& pix, const Bilinear& b, float bias) {
    const auto& cam = depth.mapCamera();
    const double scale = cam.fx / depth.fullFx();
    const double u = cam.fx * camPoint.x() / camPoint.z() + cam.cx;
    const double v = cam.fy * camPoint.y() / camPoint.z() + cam.cy;
    for (int k = 0; k < 4; ++k) {
        // A tap with no weight mixes nothing in (a vertex exactly on a pixel centre, as in an
        // RTI relief, reads that pixel alone, also on the frame's last row and column).
        const float wx = (k & 1) ? b.fx : 1.0f - b.fx, wy = (k >> 1) ? b.fy : 1.0f - b.fy;
        if (wx * wy < 1e-6f) continue;
        const double tx = b.x0 + (k & 1) - pix.x(), ty = b.y0 + (k >> 1) - pix.y();
        const int x = static_cast<int>(std::lround(u + tx * scale));
        const int y = static_cast<int>(std::lround(v + ty * scale));
        const float z = depth.depthAt(x, y);
        if (!std::isfinite(z)) return false;
        if (z < camPoint.z() - bias) return false;
    }
    return true;
}

}  // namespace

Expected<PhotoSamples> projectPhoto(const model::Mesh& mesh, const model::Camera& camera,
                                    const Eigen::Vector3d& light, const cv::Mat& photo,
                                    int photoId, const ProjectionOptions& options, const Job& job,
                                    ProjectionStats* stats) {
    if (photo.type() != CV_32FC3) return fail("internal: the photo must be linear RGB float");
    if (photo.cols != camera.width || photo.rows != camera.height)
        return fail("the photo is " + std::to_string(photo.cols) + "×" + std::to_string(photo.rows) +
                    " but its view's camera is " + std::to_string(camera.width) + "×" +
                    std::to_string(camera.height));
    if (!options.mask.empty() && (options.mask.size() != photo.size() || options.mask.type() != CV_8U))
        return fail("the mask must be an 8-bit image of the photo's size");
    const Eigen::Vector3f l = light.cast<float>().normalized();
    const int threads = job.threads();

    job.report(0.0, "depth map");
    const raster::CameraDepthMap depth(mesh, camera, options.depthMapSize, threads, false,
                                       options.depthTest);
    job.checkCancelled();
    job.report(0.3, "shadow map");
    std::optional<raster::ShadowMap> shadow;
    if (!options.keepShadowed) shadow.emplace(mesh, l, options.depthMapSize, threads, options.depthTest);
    job.checkCancelled();
    job.report(0.6, "sampling");

    const std::size_t n = mesh.vertexCount();
    std::vector<Outcome> outcome(n, Outcome::Back);
    std::vector<Rgb16> colour(n);
    const Eigen::Vector3f center = camera.center().cast<float>();
    const Eigen::Matrix3f R = camera.R.cast<float>();
    const Eigen::Vector3f t = camera.t.cast<float>();
    const float sat = static_cast<float>(options.saturation);
    const float minCosView = static_cast<float>(std::max(0.0, options.minCosView));
    const float minCosLight = static_cast<float>(std::max(0.0, options.minCosLight));

    parallelRanges(n, threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t v = begin; v < end; ++v) {
            const Eigen::Vector3f& p = mesh.positions[v];
            const Eigen::Vector3f& nrm = mesh.normals[v];
            const Eigen::Vector3f e = (center - p).normalized();
            const float ne = nrm.dot(e);
            if (!(ne > minCosView)) continue;
            if (!depth.visible(p, nrm)) {
                outcome[v] = Outcome::Hidden;
                continue;
            }
            outcome[v] = Outcome::Outside;
            const Eigen::Vector3f q = R * p + t;
            const auto pix = camera.projectCamera(q.cast<double>());
            Bilinear b{};
            if (!pix || !bilinearAt(*pix, photo.cols, photo.rows, b)) continue;
            if (!tapsOnSameSurface(depth, q, *pix, b, 2.0f * depth.bias(p, nrm))) continue;
            if (!options.mask.empty()) {
                const int mx = static_cast<int>(std::lround(pix->x())), my = static_cast<int>(std::lround(pix->y()));
                if (options.mask.at<std::uint8_t>(my, mx)) continue;
            }
            outcome[v] = Outcome::Unlit;
            if (!options.keepShadowed && (!(nrm.dot(l) > minCosLight) || !shadow->unoccluded(p, nrm))) continue;
            const cv::Vec3f& c00 = photo.at<cv::Vec3f>(b.y0, b.x0);
            const cv::Vec3f& c10 = photo.at<cv::Vec3f>(b.y0, b.x0 + 1);
            const cv::Vec3f& c01 = photo.at<cv::Vec3f>(b.y0 + 1, b.x0);
            const cv::Vec3f& c11 = photo.at<cv::Vec3f>(b.y0 + 1, b.x0 + 1);
            bool clipped = false;
            for (int ch = 0; ch < 3; ++ch)
                clipped |= c00[ch] >= sat || c10[ch] >= sat || c01[ch] >= sat || c11[ch] >= sat;
            if (clipped) {
                outcome[v] = Outcome::Saturated;
                continue;
            }
            Eigen::Vector3f value;
            for (int ch = 0; ch < 3; ++ch) {
                const float top = c00[ch] + b.fx * (c10[ch] - c00[ch]);
                const float bottom = c01[ch] + b.fx * (c11[ch] - c01[ch]);
                value[ch] = top + b.fy * (bottom - top);
            }
            const auto rgb = projection::finishSample(value, options);
            if (!rgb) {
                outcome[v] = Outcome::BeyondRange;
                continue;
            }
            colour[v] = *rgb;
            outcome[v] = Outcome::Kept;
        }
    });
    job.checkCancelled();
    auto out = projection::assemble(photoId, center, l, outcome, colour, options, stats);
    job.report(1.0, "sampling");
    return out;
}

int rangeExponentFor(const model::ColorCorrection& color, double saturation) {
    // The brightest output over raw pixels in [0, saturation)³: per output channel, every
    // positive input weight at its largest input (the tone curve is monotonic).
    const float top = static_cast<float>(saturation);
    Eigen::Vector3f in = Eigen::Vector3f::Constant(top);
    if (color.curve == model::ToneCurve::Gamma) in = in.array().pow(color.gamma.array()).matrix();
    float brightest = 0;
    for (int r = 0; r < 3; ++r) {
        float sum = color.offset[r];
        for (int k = 0; k < 3; ++k) sum += std::max(0.0f, color.matrix(r, k)) * in[k];
        brightest = std::max(brightest, sum);
    }
    int e = 0;
    while (e < kMaxRangeExponent && brightest >= static_cast<float>(1u << e)) ++e;
    return e;
}

namespace projection {

std::optional<Rgb16> finishSample(const Eigen::Vector3f& linear, const ProjectionOptions& options) {
    Eigen::Vector3f value = linear;
    const int e = std::clamp(options.rangeExponent, 0, kMaxRangeExponent);
    const float range = static_cast<float>(1u << e);
    if (options.color) {
        value = options.color->apply(value);
        if (value.maxCoeff() >= range) return std::nullopt;
    }
    if (e > 0) value /= range;  // exact: a power of two
    Rgb16 rgb;
    for (int ch = 0; ch < 3; ++ch)
        rgb[ch] = static_cast<std::uint16_t>(std::lround(std::clamp(value[ch], 0.0f, 1.0f) * 65535.0f));
    return rgb;
}

PhotoSamples assemble(int photoId, const Eigen::Vector3f& center, const Eigen::Vector3f& light,
                      const std::vector<Outcome>& outcome, const std::vector<Rgb16>& colour,
                      const ProjectionOptions& options, ProjectionStats* stats) {
    const std::size_t n = outcome.size();
    PhotoSamples out(photoId, n, center, light, options.rangeExponent);
    ProjectionStats s;
    for (std::size_t v = 0; v < n; ++v) {
        const Outcome o = outcome[v];
        if (o == Outcome::Back) continue;
        ++s.facing;
        if (o == Outcome::Hidden) continue;
        ++s.visible;
        if (o == Outcome::Outside) continue;
        ++s.inImage;
        if (o == Outcome::Unlit) continue;
        ++s.lit;
        if (o == Outcome::Saturated) {
            ++s.saturated;
            continue;
        }
        if (o == Outcome::BeyondRange) {
            ++s.beyondRange;
            continue;
        }
        ++s.kept;
        out.append(static_cast<std::uint32_t>(v), colour[v]);
    }
    out.finish();
    if (stats) *stats = s;
    return out;
}

}  // namespace projection

}  // namespace relume::samples
