#include "pipeline/light_detection.h"

#include <iomanip>
#include <sstream>

#include "calib/highlight.h"
#include "calib/sphere_light.h"
#include "model/light.h"

namespace relume::pipeline {

LightDetection detectLight(const cv::Mat& photo, const std::vector<model::SphereOutline>& spheres,
                           const model::Camera& camera, const LightDetectionOptions& options) {
    LightDetection d;
    if (spheres.empty()) {
        d.message = "the view has no sphere outline (find it, or give it)";
        return d;
    }
    const std::optional<model::Camera> intrinsics = options.orthographic ? std::nullopt : std::optional(camera);
    d.highlights.assign(spheres.size(), std::nullopt);
    std::vector<Eigen::Vector3d> directions;
    std::vector<std::string> problems;
    bool doubtful = false;
    double confidence = 1.0;
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto h = calib::detectHighlight(photo, spheres[i]);
        const std::string which = spheres.size() > 1 ? "sphere " + std::to_string(i + 1) + ": " : "";
        if (h.status == calib::DetectionStatus::Failed) {
            problems.push_back(which + h.message);
            continue;
        }
        if (h.status == calib::DetectionStatus::Doubtful) {
            doubtful = true;
            problems.push_back(which + h.message);
        }
        confidence = std::min(confidence, h.confidence);
        d.highlights[i] = h.pixel;
        directions.push_back(calib::lightFromHighlight(h.pixel, spheres[i], intrinsics));
    }
    auto joined = [&] {
        std::string m;
        for (const auto& p : problems) m += (m.empty() ? "" : "; ") + p;
        return m;
    };
    if (directions.empty()) {
        d.message = joined();
        return d;
    }
    const auto combined = calib::combineLights(directions);
    d.disagreementDeg = combined.disagreementDeg;
    if (directions.size() > 1 && combined.disagreementDeg > options.maxDisagreementDeg) {
        std::ostringstream m;
        m << std::fixed << std::setprecision(1) << "the spheres disagree by " << combined.disagreementDeg
          << "° (an outline may be off, or the light is close to the object)";
        problems.push_back(m.str());
        doubtful = true;
    }
    // Kept in the camera's frame: the world direction follows the view's pose (model/project.h).
    d.lightLp = model::cameraToLp(combined.direction).normalized();
    d.status = doubtful ? model::LightStatus::Doubtful : model::LightStatus::Ok;
    d.confidence = doubtful ? std::min(confidence, 0.5) : confidence;
    if (directions.size() < spheres.size()) problems.insert(problems.begin(), "used the spheres that showed a highlight");
    d.message = joined();
    return d;
}

std::vector<model::SphereOutline> mirrorBallsAmong(const std::vector<model::SphereOutline>& found, const cv::Mat& photo) {
    std::vector<model::SphereOutline> out;
    for (const auto& o : found)
        if (calib::looksLikeMirrorBall(photo, o)) out.push_back(o);
    return out;
}

std::optional<Eigen::Vector3d> lightFromHighlights(const std::vector<std::optional<Eigen::Vector2d>>& highlights,
                                                   const std::vector<model::SphereOutline>& spheres,
                                                   const model::Camera& camera) {
    if (highlights.size() != spheres.size()) return std::nullopt;
    std::vector<Eigen::Vector3d> directions;
    for (std::size_t i = 0; i < spheres.size(); ++i)
        if (highlights[i]) directions.push_back(calib::lightFromHighlight(*highlights[i], spheres[i], camera));
    if (directions.empty()) return std::nullopt;
    return model::cameraToLp(calib::combineLights(directions).direction).normalized();
}

void applyDetection(model::Photo& photo, const LightDetection& d) {
    photo.lightSource = model::LightSource::Sphere;
    photo.lightLp = d.lightLp;
    photo.highlights = d.highlights;
    photo.lightStatus = d.status;
    photo.lightConfidence = d.confidence;
    photo.lightMessage = d.message;
}

}  // namespace relume::pipeline
