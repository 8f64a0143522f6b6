#include "relief/photometric_stereo.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>

#include "base/parallel.h"

namespace relume::relief {

namespace {

// Rec. 709 luminance of linear RGB: ranks the observations and drives the normal solve.
constexpr float kLumR = 0.2126f, kLumG = 0.7152f, kLumB = 0.0722f;

// Below this ratio of the smallest to the largest eigenvalue of Σ L Lᵀ the lights do not pin down
// a 3D normal; 1e-3 still accepts a ring of lights only ~2° above the horizon.
constexpr double kMinLightConditioning = 1e-3;

// Same test for the lights a single pixel keeps after trimming (relative to the trace, which is
// cheaper than eigenvalues and only has to catch the degenerate case).
constexpr double kMinPixelDeterminant = 1e-9;

// |g| = albedo × |n|; below this the pixel is black under every kept light.
constexpr double kMinAlbedo = 1e-9;

constexpr int kRowsPerBand = 8;

struct Observation {
    float lum;
    int light;
};

// Orders by luminance, ties by light index so that the kept set does not depend on the order
// nth_element happens to visit equal values.
inline bool darker(const Observation& a, const Observation& b) {
    return a.lum < b.lum || (a.lum == b.lum && a.light < b.light);
}

// Per light: its direction and the six distinct entries of L Lᵀ, shared by every pixel.
struct LightTerms {
    double x, y, z;
    double xx, xy, xz, yy, yz, zz;
};

std::string sizeText(const cv::Mat& m) {
    return std::to_string(m.cols) + "x" + std::to_string(m.rows);
}

}  // namespace

Expected<NormalMap> estimateNormals(const std::vector<cv::Mat>& images,
                                    const std::vector<Eigen::Vector3d>& lights,
                                    const PhotometricStereoOptions& options, const Job& job) {
    const int count = static_cast<int>(images.size());
    if (count < 3)
        return fail("photometric stereo needs at least 3 photos under different lights, got " +
                    std::to_string(count));
    if (lights.size() != images.size())
        return fail("photometric stereo got " + std::to_string(count) + " photos but " +
                    std::to_string(lights.size()) + " light directions; give one light per photo");
    for (int i = 0; i < count; ++i) {
        const cv::Mat& img = images[i];
        if (img.empty())
            return fail("photometric stereo: photo " + std::to_string(i) + " is empty");
        if (img.type() != CV_32FC3)
            return fail("photometric stereo: photo " + std::to_string(i) +
                        " is not linear RGB float (CV_32FC3); convert it before the solve");
        if (img.size() != images[0].size())
            return fail("photometric stereo: photo " + std::to_string(i) + " is " + sizeText(img) +
                        " but photo 0 is " + sizeText(images[0]) + "; all photos must match");
        if (!lights[i].allFinite() || lights[i].norm() < 1e-9)
            return fail("photometric stereo: light " + std::to_string(i) +
                        " has no usable direction");
    }

    Eigen::Matrix3d lightMoment = Eigen::Matrix3d::Zero();
    for (const auto& l : lights) lightMoment += l * l.transpose();
    const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(
                                    lightMoment, Eigen::EigenvaluesOnly)
                                    .eigenvalues();  // ascending
    if (!(eig(0) > kMinLightConditioning * eig(2)))
        return fail("photometric stereo: the light directions are coplanar (or nearly so: "
                    "smallest/largest eigenvalue of the light matrix is " +
                    std::to_string(eig(0) / eig(2)) +
                    "); the lights must come from several elevations, not one plane");

    std::vector<LightTerms> terms(count);
    for (int k = 0; k < count; ++k) {
        const Eigen::Vector3d& l = lights[k];
        terms[k] = {l.x(),         l.y(),         l.z(),         l.x() * l.x(), l.x() * l.y(),
                    l.x() * l.z(), l.y() * l.y(), l.y() * l.z(), l.z() * l.z()};
    }

    const double dropDark = std::clamp(options.dropDarkest, 0.0, 1.0);
    const double dropBright = std::clamp(options.dropBrightest, 0.0, 1.0);
    const int minKept = std::max(options.minObservations, 3);  // 3 unknowns per pixel

    const int width = images[0].cols, height = images[0].rows;
    NormalMap out;
    out.normals = cv::Mat(height, width, CV_32FC3, cv::Scalar(0, 0, 1));
    out.albedo = cv::Mat(height, width, CV_32FC3, cv::Scalar(0, 0, 0));
    out.valid = cv::Mat(height, width, CV_8U, cv::Scalar(0));

    const int bands = (height + kRowsPerBand - 1) / kRowsPerBand;
    std::mutex progressMutex;
    int bandsDone = 0;
    job.report(0.0, "photometric stereo");

    parallelTasks(bands, job.threads(), [&](int band) {
        job.checkCancelled();
        std::vector<const cv::Vec3f*> rows(count);
        std::vector<Observation> obs(count);
        const int y0 = band * kRowsPerBand, y1 = std::min(height, y0 + kRowsPerBand);
        for (int y = y0; y < y1; ++y) {
            for (int k = 0; k < count; ++k) rows[k] = images[k].ptr<cv::Vec3f>(y);
            auto* normalRow = out.normals.ptr<cv::Vec3f>(y);
            auto* albedoRow = out.albedo.ptr<cv::Vec3f>(y);
            auto* validRow = out.valid.ptr<std::uint8_t>(y);
            for (int x = 0; x < width; ++x) {
                int m = 0;
                for (int k = 0; k < count; ++k) {
                    const cv::Vec3f& c = rows[k][x];
                    const float lum = kLumR * c[0] + kLumG * c[1] + kLumB * c[2];
                    if (std::isfinite(lum)) obs[m++] = {lum, k};  // NaN would break the ranking
                }
                const int lo = static_cast<int>(std::floor(dropDark * m));
                const int hi = m - static_cast<int>(std::floor(dropBright * m));
                if (hi - lo < minKept) continue;
                // Only the kept set matters, not its order: two partial selections suffice.
                if (lo > 0)
                    std::nth_element(obs.begin(), obs.begin() + lo, obs.begin() + m, darker);
                if (hi < m)
                    std::nth_element(obs.begin() + lo, obs.begin() + hi, obs.begin() + m, darker);

                double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
                double b0 = 0, b1 = 0, b2 = 0;
                for (int i = lo; i < hi; ++i) {
                    const LightTerms& t = terms[obs[i].light];
                    const double v = obs[i].lum;
                    a00 += t.xx, a01 += t.xy, a02 += t.xz, a11 += t.yy, a12 += t.yz, a22 += t.zz;
                    b0 += v * t.x, b1 += v * t.y, b2 += v * t.z;
                }
                // Symmetric 3x3 solve by cofactors.
                const double c00 = a11 * a22 - a12 * a12;
                const double c01 = a02 * a12 - a01 * a22;
                const double c02 = a01 * a12 - a02 * a11;
                const double c11 = a00 * a22 - a02 * a02;
                const double c12 = a01 * a02 - a00 * a12;
                const double c22 = a00 * a11 - a01 * a01;
                const double det = a00 * c00 + a01 * c01 + a02 * c02;
                const double trace = a00 + a11 + a22;
                if (!(det > kMinPixelDeterminant * trace * trace * trace)) continue;
                const double gx = (c00 * b0 + c01 * b1 + c02 * b2) / det;
                const double gy = (c01 * b0 + c11 * b1 + c12 * b2) / det;
                const double gz = (c02 * b0 + c12 * b1 + c22 * b2) / det;
                const double gNorm = std::sqrt(gx * gx + gy * gy + gz * gz);
                if (!(gNorm > kMinAlbedo)) continue;
                const double nx = gx / gNorm, ny = gy / gNorm, nz = gz / gNorm;
                if (!(nz > 0)) continue;  // facing away from the camera: not a visible surface

                double ss = 0, sr = 0, sg = 0, sb = 0;
                for (int i = lo; i < hi; ++i) {
                    const LightTerms& t = terms[obs[i].light];
                    const double s = t.x * nx + t.y * ny + t.z * nz;
                    const cv::Vec3f& c = rows[obs[i].light][x];
                    ss += s * s, sr += s * c[0], sg += s * c[1], sb += s * c[2];
                }
                if (!(ss > 1e-12)) continue;
                normalRow[x] = cv::Vec3f(static_cast<float>(nx), static_cast<float>(ny),
                                         static_cast<float>(nz));
                albedoRow[x] = cv::Vec3f(static_cast<float>(sr / ss), static_cast<float>(sg / ss),
                                         static_cast<float>(sb / ss));
                validRow[x] = 255;
            }
        }
        // Serialised: the progress callback need not be thread-safe, and fractions stay monotonic.
        std::lock_guard lock(progressMutex);
        ++bandsDone;
        job.report(static_cast<double>(bandsDone) / bands, "photometric stereo");
    });
    return out;
}

}  // namespace relume::relief
