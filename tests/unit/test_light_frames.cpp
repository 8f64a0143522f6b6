#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "model/light.h"
#include "synth/shapes.h"

using namespace relume;

TEST(LightFrames, LpConventionMatchesTheCamera) {
    // A camera at +z looking at the origin with y up: lp frame = (x right, y up, z to camera) =
    // world (x, y, z).
    const auto cam = synth::lookAtCamera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 100, 100, 40);
    EXPECT_LT((model::lpToWorld({0, 0, 1}, cam) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
    EXPECT_LT((model::lpToWorld({1, 0, 0}, cam) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);
    EXPECT_LT((model::lpToWorld({0, 1, 0}, cam) - Eigen::Vector3d(0, 1, 0)).norm(), 1e-12);
}

TEST(LightFrames, RoundTripForAnyRotation) {
    auto cam = synth::lookAtCamera({3, -2, 4}, {0.2, 0.1, 0}, {0, 0, 1}, 100, 100, 40);
    for (const Eigen::Vector3d& lp : {Eigen::Vector3d(0.3, 0.4, 0.866), Eigen::Vector3d(-0.9, 0.1, 0.42)}) {
        const Eigen::Vector3d w = model::lpToWorld(lp.normalized(), cam);
        EXPECT_LT((model::worldToLp(w, cam) - lp.normalized()).norm(), 1e-12);
        // z towards the camera: the light is on the camera's side of the scene.
        EXPECT_GT(w.dot((cam.center() - Eigen::Vector3d(0.2, 0.1, 0)).normalized()), 0);
    }
}

TEST(LightFrames, AzimuthElevation) {
    auto ae = model::azimuthElevation({0, 0, 1});
    EXPECT_NEAR(ae.elevationDeg, 90, 1e-9);
    ae = model::azimuthElevation({0, 1, 0});
    EXPECT_NEAR(ae.azimuthDeg, 90, 1e-9);
    EXPECT_NEAR(ae.elevationDeg, 0, 1e-9);
    ae = model::azimuthElevation({0.5, -0.5, std::sqrt(0.5)});
    EXPECT_NEAR(ae.azimuthDeg, 315, 1e-9);
    EXPECT_NEAR(ae.elevationDeg, 45, 1e-9);
}

TEST(LightFrames, RejectsZeroAndNonFinite) {
    EXPECT_FALSE(model::normalizedDirection({0, 0, 0}));
    EXPECT_FALSE(model::normalizedDirection({0, std::nan(""), 1}));
    EXPECT_FALSE(model::normalizedDirection({0, INFINITY, 1}));
    auto d = model::normalizedDirection({0, 0, 3});
    ASSERT_TRUE(d);
    EXPECT_NEAR(d->z(), 1.0, 1e-15);
}

// Light values are directions: huge components normalise without overflow (1e200 once stored
// [0, 0, 0]), tiny ones are refused as zero, and a unit vector normalises to itself bit for bit
// (what a project stores it reads back unchanged).
TEST(LightFrames, NormalisationNeitherOverflowsNorDrifts) {
    const std::pair<Eigen::Vector3d, Eigen::Vector3d> cases[] = {
        {{1e200, 0, 0}, {1, 0, 0}},
        {{0, 1e308, -1e308}, {0, M_SQRT1_2, -M_SQRT1_2}},
        {{1e300, 1e300, 1e300}, Eigen::Vector3d::Constant(1 / std::sqrt(3.0))}};
    for (const auto& [huge, expected] : cases) {
        auto d = model::normalizedDirection(huge);
        ASSERT_TRUE(d) << d.error().message;
        EXPECT_LT((*d - expected).norm(), 1e-12) << huge.transpose();
    }
    EXPECT_FALSE(model::normalizedDirection({1e-300, 0, 0}));
    EXPECT_FALSE(model::normalizedDirection({1e-7, 1e-7, 0}));
    for (const Eigen::Vector3d& v : {Eigen::Vector3d(0.3, 0.4, 0.866), Eigen::Vector3d(-0.1, 0.2, 0.97)}) {
        const Eigen::Vector3d unit = *model::normalizedDirection(v);
        EXPECT_EQ(*model::normalizedDirection(unit), unit);
    }
}
