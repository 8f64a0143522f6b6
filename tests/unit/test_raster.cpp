#include <gtest/gtest.h>

#include "raster/rasterizer.h"
#include "raster/surface_hit.h"
#include "raster/views.h"
#include "synth/shapes.h"

using namespace relume;

namespace {
model::Mesh quad(float z, float half) {
    model::Mesh m;
    m.positions = {{-half, -half, z}, {half, -half, z}, {half, half, z}, {-half, half, z}};
    m.normals.assign(4, Eigen::Vector3f(0, 0, 1));
    m.triangles = {{0, 1, 2}, {0, 2, 3}};
    return m;
}
model::Mesh merge(const model::Mesh& a, const model::Mesh& b) {
    model::Mesh m = a;
    const auto offset = static_cast<std::uint32_t>(a.positions.size());
    m.positions.insert(m.positions.end(), b.positions.begin(), b.positions.end());
    m.normals.insert(m.normals.end(), b.normals.begin(), b.normals.end());
    for (auto t : b.triangles) m.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    return m;
}
}  // namespace

TEST(Raster, DepthOfAPlaneIsExact) {
    const auto cam = synth::lookAtCamera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 64, 48, 40);
    const auto mesh = quad(0.0f, 10.0f);
    const raster::CameraDepthMap depth(mesh, cam, 2048, 2);
    for (int y = 0; y < 48; y += 7)
        for (int x = 0; x < 64; x += 9) EXPECT_NEAR(depth.depthAt(x, y), 5.0f, 1e-4f);
}

TEST(Raster, BandsGiveTheSameBufferAsOneThread) {
    const auto mesh = synth::makeIcosphere(3);
    const auto cam = synth::lookAtCamera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 97, 83, 40);
    const auto sv = raster::projectPinhole(mesh, cam);
    const auto one = raster::rasterize(sv, mesh.triangles, 97, 83, {true, 1});
    const auto many = raster::rasterize(sv, mesh.triangles, 97, 83, {true, 3});
    EXPECT_EQ(one.w, many.w);
    EXPECT_EQ(one.triangle, many.triangle);
}

TEST(Raster, OccludedPointsAreHiddenAndShadowed) {
    // A small quad at z = 1 in front of a large one at z = 0; camera and light both on +z.
    const auto mesh = merge(quad(0.0f, 2.0f), quad(1.0f, 0.3f));
    const auto cam = synth::lookAtCamera({0, 0, 6}, {0, 0, 0}, {0, 1, 0}, 200, 200, 40);
    const raster::CameraDepthMap depth(mesh, cam, 2048, 1);
    const Eigen::Vector3f n(0, 0, 1);
    EXPECT_FALSE(depth.visible({0, 0, 0}, n));      // behind the small quad
    EXPECT_TRUE(depth.visible({0, 0, 1}, n));       // the small quad itself
    EXPECT_TRUE(depth.visible({1.5f, 1.5f, 0}, n));  // beside it
    const raster::ShadowMap shadow(mesh, Eigen::Vector3f(0, 0, 1), 512, 1);
    EXPECT_FALSE(shadow.lit({0.1f, -0.1f, 0}, n));
    EXPECT_TRUE(shadow.lit({1.0f, 1.0f, 0}, n));
    EXPECT_TRUE(shadow.lit({0, 0, 1}, n));
    EXPECT_FALSE(shadow.lit({1.0f, 1.0f, 0}, Eigen::Vector3f(0, 0, -1)));  // facing away: N·L ≤ 0
    // A light from +x casts the shadow towards −x: (−0.45, 0, 0) is shadowed, (0.45, 0, 0) lit.
    const raster::ShadowMap oblique(mesh, Eigen::Vector3f(0.5f, 0, 1).normalized(), 512, 1);
    EXPECT_FALSE(oblique.lit({-0.45f, 0, 0}, n));
    EXPECT_TRUE(oblique.lit({0.45f, 0, 0}, n));
}

TEST(Raster, EveryVertexOfASmoothSphereIsVisibleAndLitFromItsSide) {
    const auto mesh = synth::makeIcosphere(4);
    const auto cam = synth::lookAtCamera({0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 300, 300, 40);
    const raster::CameraDepthMap depth(mesh, cam, 2048, 2);
    const raster::ShadowMap shadow(mesh, Eigen::Vector3f(0, 0, 1), 1024, 2);
    const Eigen::Vector3f c = cam.center().cast<float>();
    std::size_t facing = 0, visible = 0, lit = 0, litExpected = 0;
    for (std::size_t i = 0; i < mesh.vertexCount(); ++i) {
        const auto& p = mesh.positions[i];
        const auto& n = mesh.normals[i];
        if (n.dot((c - p).normalized()) > 0.05f) {
            ++facing;
            visible += depth.visible(p, n);
        }
        if (n.z() > 0.05f) {
            ++litExpected;
            lit += shadow.lit(p, n);
        }
    }
    EXPECT_EQ(visible, facing);  // a convex object hides nothing from itself
    EXPECT_EQ(lit, litExpected);
}

TEST(Raster, SurfaceHitIsPerspectiveCorrect) {
    const auto mesh = quad(0.0f, 1.0f);
    auto cam = synth::lookAtCamera({0.3, -0.2, 3}, {0, 0, 0}, {0, 1, 0}, 120, 100, 50);
    const raster::SurfaceCaster caster(mesh, cam, 1);
    for (int y = 10; y < 100; y += 17)
        for (int x = 10; x < 120; x += 13) {
            const auto hit = caster.hit(x, y);
            if (!hit) continue;
            auto p = cam.project(hit->point.cast<double>());
            ASSERT_TRUE(p);
            EXPECT_NEAR(p->x(), x, 1e-3);
            EXPECT_NEAR(p->y(), y, 1e-3);
            EXPECT_NEAR(hit->point.z(), 0.0f, 1e-5f);
        }
    // With lens distortion the hit still reprojects onto its pixel.
    cam.dist = {-0.2, 0.05, 0.001, -0.001, 0};
    const raster::SurfaceCaster distorted(mesh, cam, 1);
    const auto hit = distorted.hit(30, 70);
    ASSERT_TRUE(hit);
    auto p = cam.project(hit->point.cast<double>());
    EXPECT_NEAR(p->x(), 30, 1e-2);
    EXPECT_NEAR(p->y(), 70, 1e-2);
}
