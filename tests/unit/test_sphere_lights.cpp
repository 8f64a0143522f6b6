#include <gtest/gtest.h>

#include <numbers>

#include "calib/highlight.h"
#include "calib/sphere_outline.h"
#include "calib/sphere_light.h"
#include "model/light.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

using namespace relume;

namespace {
double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

// A chrome sphere alone in the frame, its exact outline, and a camera.
struct SphereScene {
    model::Camera camera = synth::lookAtCamera({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 800, 600, 45);
    synth::Sphere sphere;
    model::SphereOutline outline;
    SphereScene(const Eigen::Vector2d& pixel, double radiusPx) {
        const Eigen::Vector3d ray((pixel.x() - camera.cx) / camera.fx, (pixel.y() - camera.cy) / camera.fy, 1);
        const double depth = 10;
        sphere = {camera.R.transpose() * (ray * depth - camera.t), radiusPx / camera.fx * depth};
        outline = trueOutline();
    }
    // The exact image of the sphere (an ellipse off-axis): the cone of rays tangent to it.
    model::SphereOutline trueOutline() const {
        auto fitted = calib::fitOutline(synth::sphereSilhouette(camera, sphere), true);
        EXPECT_TRUE(fitted) << fitted.error().message;
        return *fitted;
    }
    cv::Mat photo(const Eigen::Vector3d& lightWorld, double radiance = 4.0) const {
        synth::SyntheticPhotoOptions o;
        o.sphere = sphere;
        o.highlightRadiance = radiance;
        o.lightAngularRadiusDeg = 3.0;
        static const synth::CoefficientMaterial material(model::ReflectanceModel::Cubic, {});
        return synth::renderSyntheticPhoto(model::Mesh{}, material, camera, lightWorld, o);
    }
};
}  // namespace

TEST(SphereLight, OrthographicFormula) {
    // Highlight at the centre: the light is at the camera; halfway to the rim: 60° off axis.
    const auto o = model::SphereOutline::circle({100, 100}, 50);
    EXPECT_LT(angleDeg(calib::lightFromHighlight({100, 100}, o, std::nullopt), {0, 0, -1}), 1e-9);
    const Eigen::Vector3d l = calib::lightFromHighlight({125, 100}, o, std::nullopt);
    EXPECT_NEAR(angleDeg(l, {0, 0, -1}), 60.0, 1e-9);
    EXPECT_GT(l.x(), 0);  // highlight right of centre: the light is to the right
}

TEST(SphereLight, PerspectiveIsExactForAnOffAxisSphere) {
    const SphereScene scene({700, 90}, 30);
    for (const Eigen::Vector3d& lp : {Eigen::Vector3d(0.3, 0.2, 0.93), Eigen::Vector3d(-0.7, 0.1, 0.7)}) {
        const Eigen::Vector3d world = model::lpToWorld(lp.normalized(), scene.camera);
        const auto h = calib::detectHighlight(scene.photo(world), scene.outline);
        ASSERT_EQ(h.status, calib::DetectionStatus::Ok) << h.message;
        const Eigen::Vector3d persp = calib::lightFromHighlight(h.pixel, scene.outline, scene.camera);
        const Eigen::Vector3d ortho = calib::lightFromHighlight(h.pixel, scene.outline, std::nullopt);
        EXPECT_LT(angleDeg(persp, scene.camera.R * world), 0.5);
        // The orthographic formula is off by about the sphere's angle from the optical axis.
        EXPECT_GT(angleDeg(ortho, scene.camera.R * world), 5.0);
    }
}

TEST(SphereLight, CombinesSpheresAndReportsDisagreement) {
    const auto c = calib::combineLights({Eigen::Vector3d(0, 0, -1), Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX()) *
                                                                         Eigen::Vector3d(0, 0, -1)});
    EXPECT_NEAR(c.disagreementDeg, 0.573, 0.01);  // half of 1.146°
    EXPECT_NEAR(c.direction.norm(), 1.0, 1e-12);
}

TEST(Highlight, FailuresSayWhy) {
    const SphereScene scene({400, 300}, 40);
    auto dark = calib::detectHighlight(cv::Mat(600, 800, CV_32FC3, cv::Scalar(0, 0, 0)), scene.outline);
    EXPECT_EQ(dark.status, calib::DetectionStatus::Failed);
    EXPECT_NE(dark.message.find("too dark"), std::string::npos);
    // A light behind the sphere: no highlight on its visible half.
    auto behind = calib::detectHighlight(scene.photo(model::lpToWorld({0, 0, -1}, scene.camera)), scene.outline);
    EXPECT_EQ(behind.status, calib::DetectionStatus::Failed) << behind.message;
    EXPECT_NE(behind.message.find("no highlight"), std::string::npos) << behind.message;
    // Two equal highlights (a second lamp): doubtful, with the distance.
    cv::Mat two = scene.photo(model::lpToWorld(Eigen::Vector3d(0.3, 0.3, 0.9).normalized(), scene.camera));
    cv::Mat second = scene.photo(model::lpToWorld(Eigen::Vector3d(-0.4, -0.2, 0.9).normalized(), scene.camera));
    cv::max(two, second, two);
    auto rival = calib::detectHighlight(two, scene.outline);
    EXPECT_EQ(rival.status, calib::DetectionStatus::Doubtful);
    EXPECT_NE(rival.message.find("two candidate highlights"), std::string::npos) << rival.message;
    EXPECT_LE(rival.confidence, 0.5);
}

TEST(Highlight, ClippedBlobGivesItsCentre) {
    const SphereScene scene({400, 300}, 60);
    const Eigen::Vector3d world = model::lpToWorld(Eigen::Vector3d(0.2, -0.3, 0.93).normalized(), scene.camera);
    const auto clipped = calib::detectHighlight(scene.photo(world, 20.0), scene.outline);
    const auto soft = calib::detectHighlight(scene.photo(world, 0.9), scene.outline);
    ASSERT_EQ(clipped.status, calib::DetectionStatus::Ok) << clipped.message;
    ASSERT_EQ(soft.status, calib::DetectionStatus::Ok) << soft.message;
    EXPECT_TRUE(clipped.clipped);
    EXPECT_LT((clipped.pixel - soft.pixel).norm(), 0.15);
    EXPECT_GT(clipped.confidence, 0.8);
}
