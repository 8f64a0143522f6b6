// The studio's pure parts: the viewport camera (a view fitted into the widget, orbit, pan, zoom),
// the display modes' names and colours, the photos' states, the light dial's geometry.
#include <gtest/gtest.h>

#include <cmath>

#include "panels/light_dial.h"
#include "panels/photo_status.h"
#include "viewport/display_modes.h"
#include "viewport/orbit_camera.h"
#include "model/light.h"

namespace relume::studio {
namespace {

model::Camera viewCamera() {
    model::Camera c;
    c.width = 640;
    c.height = 480;
    c.fx = c.fy = 800;
    c.cx = 319.5;
    c.cy = 239.5;
    c.t = {0.05, -0.02, 2.0};
    return c;
}

TEST(StudioOrbit, AViewFittedToItsOwnSizeIsTheViewsCamera) {
    const model::Camera v = viewCamera();
    Eigen::Vector4d placed;
    const model::Camera c = fitCameraToWidget(v, 640, 480, &placed);
    EXPECT_EQ(c.width, 640);
    EXPECT_DOUBLE_EQ(c.fx, v.fx);
    EXPECT_DOUBLE_EQ(c.cx, v.cx);
    EXPECT_DOUBLE_EQ(c.cy, v.cy);
    EXPECT_TRUE(placed.isApprox(Eigen::Vector4d(0, 0, 640, 480)));
}

TEST(StudioOrbit, AViewFittedToAWiderWidgetIsLetterboxedAndProjectsTheSameRelativePoint) {
    const model::Camera v = viewCamera();
    Eigen::Vector4d placed;
    const model::Camera c = fitCameraToWidget(v, 1280, 600, &placed);
    EXPECT_NEAR(placed[2], 800, 1e-9);  // scale 1.25 (the height limits)
    EXPECT_NEAR(placed[0], 240, 1e-9);
    const Eigen::Vector3d world(0.1, 0.07, 0.3);
    const Eigen::Vector2d inView = *v.project(world), inWidget = *c.project(world);
    // The same point of the image: widget = offset + (view + 0.5) × scale − 0.5.
    EXPECT_NEAR(inWidget.x(), placed[0] + (inView.x() + 0.5) * 1.25 - 0.5, 1e-9);
    EXPECT_NEAR(inWidget.y(), placed[1] + (inView.y() + 0.5) * 1.25 - 0.5, 1e-9);
}

TEST(StudioOrbit, OrbitKeepsTheTargetInPlacePanMovesItZoomComesCloser) {
    OrbitCamera o;
    const Eigen::Vector3d target(0, 0, 0);
    o.reset(viewCamera(), target);
    const Eigen::Vector2d at = *o.camera().project(target);
    o.orbit(40, -25);
    EXPECT_TRUE(o.camera().project(target)->isApprox(at, 1e-9));
    EXPECT_NEAR((o.camera().R * o.camera().R.transpose() - Eigen::Matrix3d::Identity()).norm(), 0, 1e-12);
    EXPECT_GT((o.camera().center() - viewCamera().center()).norm(), 0.1);  // it moved around the object
    o.pan(10, 0);
    EXPECT_NEAR(o.camera().project(target)->x() - at.x(), 10, 1e-6);
    const double distance = (o.camera().center() - target).norm();
    o.zoom(0.5);
    EXPECT_NEAR((o.camera().center() - target).norm() / distance, 0.5, 0.02);
}

TEST(StudioModes, NamesRoundTripAndColoursFollowTheirLegend) {
    for (DisplayMode m : kDisplayModes) EXPECT_EQ(parseMode(modeName(m)), m);
    EXPECT_FALSE(parseMode("shiny"));
    EXPECT_EQ(gapColour(0)[1], 0.8f);
    EXPECT_EQ(gapColour(kGapRedDeg)[0], 1.0f);
    EXPECT_LT(gapColour(kGapRedDeg)[1], 0.01f);
    EXPECT_EQ(gapColour(std::nanf("")), kNoData);
    EXPECT_EQ(sampleColour(0), kNoData);
    EXPECT_LT(sampleColour(1)[0], sampleColour(64)[0]);
    EXPECT_EQ(sampleColour(64), sampleColour(1000));
    EXPECT_NE(stateColour(fit::VertexState::Fitted), stateColour(fit::VertexState::Unobserved));
}

TEST(StudioPhotos, StatesNameWhatTheOperatorNeedsToKnow) {
    model::Photo p;
    EXPECT_EQ(photoState(p), PhotoState::New);
    p.lightLp = Eigen::Vector3d::UnitZ();
    p.lightSource = model::LightSource::Sphere;
    EXPECT_EQ(photoState(p), PhotoState::LightFound);
    p.lightStatus = model::LightStatus::Doubtful;
    EXPECT_EQ(photoState(p), PhotoState::Doubtful);
    p.lightStatus = model::LightStatus::Ok;
    p.status = model::PhotoStatus::Projected;
    EXPECT_EQ(photoState(p), PhotoState::Projected);
    p.role = model::PhotoRole::Control;
    EXPECT_EQ(photoState(p), PhotoState::Control);
    p.role = model::PhotoRole::Skipped;
    EXPECT_EQ(photoStateName(photoState(p)), "skipped");
}

TEST(StudioDial, AzimuthElevationRoundTripsAndTheDialMapsDirectionsBack) {
    for (double az : {-150.0, -30.0, 0.0, 45.0, 120.0})
        for (double el : {5.0, 30.0, 75.0}) {
            const auto ae = model::azimuthElevation(lightFromAzimuthElevation(az, el));
            EXPECT_NEAR(std::remainder(ae.azimuthDeg - az, 360.0), 0, 1e-9);  // 0..360
            EXPECT_NEAR(ae.elevationDeg, el, 1e-9);
        }
    LightDial dial;
    dial.resize(300, 300);
    const Eigen::Vector3d l = lightFromAzimuthElevation(60, 40);
    EXPECT_TRUE(dial.fromWidget(dial.toWidget(l)).isApprox(l, 1e-9));
}

}  // namespace
}  // namespace relume::studio
