#include "lab/light_experiments.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>

#include "calib/highlight.h"
#include "calib/sphere_light.h"
#include "calib/sphere_outline.h"
#include "io/image_io.h"
#include "model/color.h"
#include "model/light.h"
#include "synth/acquisition.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

namespace relume::lab {
namespace fs = std::filesystem;

namespace {

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// What an 8-bit camera makes of a linear image: sRGB encoding, noise, rounding; then linear again.
cv::Mat eightBitWithNoise(const cv::Mat& linear, double sigmaLevels, std::mt19937& rng,
                          const std::optional<cv::Rect>& region) {
    std::normal_distribution<float> noise(0.0f, static_cast<float>(sigmaLevels));
    cv::Mat out(linear.size(), CV_32FC3, cv::Scalar(0, 0, 0));
    const cv::Rect r = region.value_or(cv::Rect(0, 0, linear.cols, linear.rows));
    for (int y = r.y; y < r.y + r.height; ++y) {
        const auto* src = linear.ptr<cv::Vec3f>(y);
        auto* dst = out.ptr<cv::Vec3f>(y);
        for (int x = r.x; x < r.x + r.width; ++x)
            for (int c = 0; c < 3; ++c) {
                const float level = std::round(model::linearToSrgb(src[x][c]) * 255.0f + noise(rng));
                dst[x][c] = model::srgbToLinear(std::clamp(level, 0.0f, 255.0f) / 255.0f);
            }
    }
    return out;
}

const model::SphereOutline* closest(const std::vector<model::SphereOutline>& found, const Eigen::Vector2d& to) {
    const model::SphereOutline* best = nullptr;
    for (const auto& o : found)
        if (!best || (o.center - to).norm() < (best->center - to).norm()) best = &o;
    return best;
}

// The exact image outline of a sphere: the ellipse through the projections of its tangent rays.
model::SphereOutline silhouette(const model::Camera& camera, const synth::Sphere& sphere) {
    return *calib::fitOutline(synth::sphereSilhouette(camera, sphere), true);
}

// How far (pixels) the outline's curve strays from the sphere's true silhouette: the cone of rays
// tangent to the sphere, whose image is an ellipse under perspective.
double outlineErrorPx(const model::SphereOutline& o, const model::Camera& camera, const synth::Sphere& sphere) {
    const Eigen::Vector3d axis = (camera.R * sphere.center + camera.t).normalized();
    const double halfAngle = std::asin(sphere.radius / (camera.R * sphere.center + camera.t).norm());
    double worst = 0;
    for (int k = 0; k < 64; ++k) {
        const double t = 2 * std::numbers::pi * k / 64;
        const double ca = std::cos(o.angle), sa = std::sin(o.angle);
        const double u = (o.isEllipse ? o.a : o.radius) * std::cos(t), v = (o.isEllipse ? o.b : o.radius) * std::sin(t);
        const Eigen::Vector2d p = o.center + Eigen::Vector2d(ca * u - sa * v, sa * u + ca * v);
        const Eigen::Vector3d ray = Eigen::Vector3d((p.x() - camera.cx) / camera.fx, (p.y() - camera.cy) / camera.fy, 1).normalized();
        const double off = std::acos(std::clamp(ray.dot(axis), -1.0, 1.0)) - halfAngle;
        worst = std::max(worst, std::abs(off) * camera.fx);
    }
    return worst;
}

}  // namespace

void LightAccuracy::summarise() {
    if (errorsDeg.empty()) return;
    std::vector<double> sorted = errorsDeg;
    std::sort(sorted.begin(), sorted.end());
    meanDeg = 0;
    for (double e : sorted) meanDeg += e / sorted.size();
    medianDeg = sorted[sorted.size() / 2];
    maxDeg = sorted.back();
}

Expected<LightAccuracy> runSyntheticSphereLights(const SphereLightSpec& spec) {
    LightAccuracy acc;
    std::mt19937 rng(spec.seed);
    const model::Mesh nothing;  // the sphere alone
    const synth::CoefficientMaterial material(model::ReflectanceModel::Cubic, {});
    const auto camera = synth::lookAtCamera({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, spec.width, spec.height, spec.fovYDeg);
    const auto lightsLp = synth::hemisphereLights(spec.lights, spec.minElevationDeg, spec.maxElevationDeg, 0.0, spec.seed);
    for (std::size_t k = 0; k < spec.placements.size(); ++k) {
        const auto& pl = spec.placements[k];
        const double depth = 10.0;
        const Eigen::Vector2d px(pl.imagePosition.x() * (spec.width - 1), pl.imagePosition.y() * (spec.height - 1));
        synth::SyntheticPhotoOptions options;
        options.lightAngularRadiusDeg = spec.lampRadiusDeg;
        const Eigen::Vector3d centerCam((px.x() - camera.cx) / camera.fx, (px.y() - camera.cy) / camera.fy, 1.0);
        // A sphere whose image is about diameterFraction × width across.
        const double radius = 0.5 * pl.diameterFraction * spec.width / camera.fx * depth * centerCam.norm();
        options.sphere = synth::Sphere{camera.R.transpose() * (centerCam.normalized() * depth * centerCam.norm() - camera.t),
                                       radius};
        std::optional<model::SphereOutline> outline;
        for (int i = 0; i < spec.lights; ++i) {
            const Eigen::Vector3d world = model::lpToWorld(lightsLp[i], camera);
            // The first photo whole (the outline is found on it), the others around the sphere.
            if (outline) options.region = calib::outlineBounds(*outline, {spec.width, spec.height}, 8);
            const cv::Mat photo = eightBitWithNoise(synth::renderSyntheticPhoto(nothing, material, camera, world, options),
                                                    spec.noiseLevels, rng, options.region);
            if (!outline) {
                auto found = calib::detectSpheres(photo);
                if (!found) return failWithContext(found.error(), "placement " + std::to_string(k + 1) + ": ");
                outline = *closest(*found, px);
                if (spec.trueOutline) outline = silhouette(camera, *options.sphere);
                acc.outlineErrorPx = std::max(acc.outlineErrorPx, outlineErrorPx(*outline, camera, *options.sphere));
            }
            const auto h = calib::detectHighlight(photo, *outline);
            acc.names.push_back("placement " + std::to_string(k + 1) + " light " + std::to_string(i));
            if (h.status == calib::DetectionStatus::Failed) {
                ++acc.failed;
                continue;
            }
            acc.doubtful += h.status == calib::DetectionStatus::Doubtful;
            const Eigen::Vector3d estimate = calib::lightFromHighlight(h.pixel, *outline, camera);
            acc.errorsDeg.push_back(angleDeg(estimate, camera.R * world));
        }
    }
    acc.summarise();
    return acc;
}

Expected<LightAccuracy> runUwChromeLights(const fs::path& folder, bool useDetectedOutline) {
    LightAccuracy acc;
    std::ifstream in(folder / "lights.txt");
    if (!in) return fail((folder / "lights.txt").string() + ": cannot read");
    int count = 0;
    in >> count;
    std::vector<Eigen::Vector3d> truth(std::max(count, 0));
    for (auto& t : truth) in >> t.x() >> t.y() >> t.z();
    if (!in || count != 12) return fail((folder / "lights.txt").string() + ": expected 12 directions");
    std::vector<cv::Mat> photos;
    for (int i = 0; i < count; ++i) {
        auto img = io::loadLinearImage(folder / "chrome" / ("chrome." + std::to_string(i) + ".png"));
        if (!img) return std::unexpected(img.error());
        photos.push_back(img->rgb);
    }
    // The outline as a user gives it: rim points, here the boundary of the set's own mask.
    auto mask = io::loadLinearImage(folder / "chrome" / "chrome.mask.png");
    if (!mask) return std::unexpected(mask.error());
    cv::Mat gray, m8;
    cv::cvtColor(mask->rgb, gray, cv::COLOR_RGB2GRAY);
    m8 = gray > 0.5f;
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(m8, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    if (contours.empty()) return fail("uw_psm chrome.mask.png: the mask is empty");
    const auto& rim = *std::max_element(contours.begin(), contours.end(),
                                        [](const auto& a, const auto& b) { return a.size() < b.size(); });
    std::vector<Eigen::Vector2d> points;
    for (const auto& p : rim) points.emplace_back(p.x, p.y);
    auto given = calib::fitOutline(points, false);
    if (!given) return failWithContext(given.error(), "uw_psm mask outline: ");
    model::SphereOutline outline = *given;
    // The automatic outline, compared with the given one; used when found.
    if (auto found = calib::detectSpheres(photos.front()); found) {
        acc.outlineErrorPx = std::max((found->front().center - outline.center).norm(),
                                      std::abs(found->front().radius - outline.radius));
        if (useDetectedOutline) outline = found->front();
    } else {
        acc.outlineErrorPx = -1;  // not found
        if (useDetectedOutline) return failWithContext(found.error(), "uw_psm chrome.0.png: ");
    }
    for (int i = 0; i < count; ++i) {
        acc.names.push_back("chrome." + std::to_string(i));
        const auto h = calib::detectHighlight(photos[i], outline);
        if (h.status == calib::DetectionStatus::Failed) {
            ++acc.failed;
            continue;
        }
        acc.doubtful += h.status == calib::DetectionStatus::Doubtful;
        const Eigen::Vector3d cv = calib::lightFromHighlight(h.pixel, outline, std::nullopt);
        acc.errorsDeg.push_back(angleDeg(Eigen::Vector3d(cv.x(), -cv.y(), -cv.z()), truth[i]));
    }
    acc.summarise();
    return acc;
}

}  // namespace relume::lab
