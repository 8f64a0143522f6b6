#include <gtest/gtest.h>

#include "model/light.h"
#include "samples/projection.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

using namespace relume;

namespace {
struct Scene {
    model::Mesh mesh = synth::makeIcosphere(4);
    model::Camera camera = synth::lookAtCamera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 320, 320, 40);
};
}  // namespace

TEST(Projection, SamplesMatchTheRenderedMaterial) {
    Scene s;
    const auto material = synth::CoefficientMaterial::smooth(s.mesh, model::ReflectanceModel::Cubic);
    const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.5, 0.8).normalized();
    const cv::Mat photo = synth::renderSyntheticPhoto(s.mesh, material, s.camera, light);
    samples::ProjectionStats stats;
    auto p = samples::projectPhoto(s.mesh, s.camera, light, photo, 1, {}, Job::quiet(), &stats);
    ASSERT_TRUE(p) << p.error().message;
    EXPECT_GT(stats.kept, s.mesh.vertexCount() / 4);
    const Eigen::Vector3f c = s.camera.center().cast<float>(), l = light.cast<float>();
    double maxError = 0;
    std::size_t keptNotLit = 0;
    for (std::uint32_t v = 0; v < s.mesh.vertexCount(); ++v) {
        if (!p->has(v)) continue;
        const auto& n = s.mesh.normals[v];
        keptNotLit += n.dot(l) <= 0;
        const Eigen::Vector3f e = (c - s.mesh.positions[v]).normalized();
        const float x = samples::reflectedDotEye(n, l, e);
        const auto& coefficients = material.coefficients()[v];
        for (int ch = 0; ch < 3; ++ch) {
            const double truth = model::evalCubic(&coefficients[ch * 4], x);
            const double err = std::abs(p->rgb()[p->indexOf(v)][ch] / 65535.0 - truth);
            maxError = std::max(maxError, err);
        }
    }
    EXPECT_EQ(keptNotLit, 0u);
    EXPECT_LT(maxError, 2e-3);
    EXPECT_EQ(stats.kept + stats.saturated, stats.lit);
}

TEST(Projection, DropsHiddenShadowedSaturatedAndMaskedVertices) {
    Scene s;
    // A small sphere between the camera and the big one, and between the light and the big one.
    auto occluder = synth::makeIcosphere(2, 0.3f, Eigen::Vector3f(0, 0, 1.8f));
    const auto offset = static_cast<std::uint32_t>(s.mesh.positions.size());
    s.mesh.positions.insert(s.mesh.positions.end(), occluder.positions.begin(), occluder.positions.end());
    s.mesh.normals.insert(s.mesh.normals.end(), occluder.normals.begin(), occluder.normals.end());
    for (auto t : occluder.triangles) s.mesh.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    const Eigen::Vector3d light(0, 0, 1);
    cv::Mat photo(320, 320, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
    auto p = samples::projectPhoto(s.mesh, s.camera, light, photo, 1, {});
    ASSERT_TRUE(p);
    // The front pole of the big sphere is hidden (and shadowed); a vertex at 60° from the axis is kept.
    std::uint32_t pole = 0, side = 0;
    float bestPole = -2, bestSide = 2;
    for (std::uint32_t v = 0; v < offset; ++v) {
        const auto& q = s.mesh.positions[v];
        if (q.z() > bestPole) bestPole = q.z(), pole = v;
        const float d = std::abs(q.z() - 0.5f) + std::abs(q.y());
        if (d < bestSide && q.x() > 0) bestSide = d, side = v;
    }
    EXPECT_FALSE(p->has(pole));
    EXPECT_TRUE(p->has(side));
    // A clipped photo keeps nothing; a mask removes what it covers.
    cv::Mat white(320, 320, CV_32FC3, cv::Scalar(1, 1, 1));
    samples::ProjectionStats stats;
    auto clipped = samples::projectPhoto(s.mesh, s.camera, light, white, 2, {}, Job::quiet(), &stats);
    ASSERT_TRUE(clipped);
    EXPECT_EQ(clipped->keptCount(), 0u);
    EXPECT_GT(stats.saturated, 100u);
    samples::ProjectionOptions masked;
    masked.mask = cv::Mat(320, 320, CV_8U, cv::Scalar(255));
    auto none = samples::projectPhoto(s.mesh, s.camera, light, photo, 3, masked);
    ASSERT_TRUE(none);
    EXPECT_EQ(none->keptCount(), 0u);
}

TEST(Projection, PhotoOfTheWrongSizeIsRefused) {
    Scene s;
    cv::Mat photo(100, 120, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
    auto p = samples::projectPhoto(s.mesh, s.camera, {0, 0, 1}, photo, 1, {});
    ASSERT_FALSE(p);
    EXPECT_NE(p.error().message.find("120×100"), std::string::npos);
}
