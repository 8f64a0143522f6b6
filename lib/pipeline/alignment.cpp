#include "pipeline/alignment.h"

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "io/exif_focal.h"
#include "io/image_io.h"
#include "model/color.h"

namespace relume::pipeline {

Expected<cv::Mat> loadAlignmentPhoto(const std::filesystem::path& path) {
    auto image = io::loadLinearImage(path);
    if (!image) return std::unexpected(image.error());
    cv::Mat gray(image->rgb.rows, image->rgb.cols, CV_8U);
    for (int y = 0; y < gray.rows; ++y) {
        const cv::Vec3f* in = image->rgb.ptr<cv::Vec3f>(y);
        std::uint8_t* out = gray.ptr<std::uint8_t>(y);
        for (int x = 0; x < gray.cols; ++x) {
            const float luminance = 0.2126f * in[x][0] + 0.7152f * in[x][1] + 0.0722f * in[x][2];
            out[x] = static_cast<std::uint8_t>(std::lround(255.0f * model::linearToSrgb(std::clamp(luminance, 0.0f, 1.0f))));
        }
    }
    return gray;
}

Expected<model::Camera> cameraFromPhoto(const std::filesystem::path& photo, std::optional<double> focalPx,
                                        std::string* how) {
    auto image = io::loadLinearImage(photo);
    if (!image) return std::unexpected(image.error());
    model::Camera c;
    c.width = image->rgb.cols;
    c.height = image->rgb.rows;
    c.cx = 0.5 * (c.width - 1);
    c.cy = 0.5 * (c.height - 1);
    std::string source = "given";
    if (!focalPx) {
        focalPx = io::exifFocalPixels(photo, c.width, c.height, &source);
        if (!focalPx)
            return fail(ErrorCode::NoFocal,
                        photo.filename().string() + " has no EXIF focal length (or sensor size); give the focal in pixels, or a camera",
                        {-1, "", photo.string()});
        source = "EXIF " + source;
    }
    if (!(*focalPx > 0)) return fail("the focal must be positive");
    c.fx = c.fy = *focalPx;
    if (how) *how = source;
    return c;
}

namespace {
Eigen::Vector3d randomUnit(std::mt19937& rng) {
    std::normal_distribution<double> n(0, 1);
    Eigen::Vector3d v;
    do v = {n(rng), n(rng), n(rng)};
    while (v.norm() < 1e-9);
    return v.normalized();
}
}  // namespace

model::Camera perturbCamera(const model::Camera& c, const CameraPerturbation& p, double distance, std::mt19937& rng) {
    model::Camera out = c;
    const Eigen::Vector3d centre = c.center() + randomUnit(rng) * p.translationShare * distance;
    out.R = Eigen::AngleAxisd(p.rotationDeg * std::numbers::pi / 180, randomUnit(rng)).toRotationMatrix() * c.R;
    out.t = -out.R * centre;
    const double sign = std::uniform_int_distribution<int>(0, 1)(rng) ? 1.0 : -1.0;
    out.fx *= 1 + sign * p.focalShare;
    out.fy *= 1 + sign * p.focalShare;
    return out;
}

double sceneDistance(const model::Mesh& mesh, const model::Camera& c) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    std::size_t n = 0;
    for (const auto& p : mesh.positions) {
        const auto px = c.project(p.cast<double>());
        if (!px || px->x() < 0 || px->y() < 0 || px->x() > c.width - 1 || px->y() > c.height - 1) continue;
        sum += p.cast<double>();
        ++n;
    }
    if (n == 0) return 0;
    return (sum / static_cast<double>(n) - c.center()).norm();
}

}  // namespace relume::pipeline
