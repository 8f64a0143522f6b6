// Mutual-information alignment: the measure, the parameterisation, the refinement on a
// synthetic photo of the bunny (the project's renderer, Lambert + GGX material), its refusals and
// the overlay.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "align/geometric_render.h"
#include "align/mi_refine.h"
#include "align/mutual_information.h"
#include "align/occlusion.h"
#include "align/overlay.h"
#include "align/reprojection.h"
#include "io/mesh_io.h"
#include "lab/align_experiments.h"
#include "support/test_support.h"

using namespace relume;

namespace {

cv::Mat noiseImage(int w, int h, unsigned seed) {
    cv::Mat m(h, w, CV_8U);
    cv::RNG rng(seed);
    rng.fill(m, cv::RNG::UNIFORM, 0, 256);
    return m;
}

align::GeometricImage asRender(const cv::Mat& gray8) {
    align::GeometricImage g;
    gray8.convertTo(g.value, CV_32F, 1.0 / 255);
    g.covered = cv::Mat(gray8.size(), CV_8U, cv::Scalar(1));
    g.coverage = 1;
    return g;
}

// A pinhole camera with the principal point at the image centre, looking down +z.
model::Camera pinhole(int width, int height, double focal) {
    model::Camera c;
    c.width = width;
    c.height = height;
    c.fx = c.fy = focal;
    c.cx = 0.5 * (width - 1);
    c.cy = 0.5 * (height - 1);
    return c;
}

}  // namespace

TEST(MutualInformation, IsHighForTheSameImageAndNearZeroForIndependentOnes) {
    cv::Mat a = noiseImage(200, 150, 1), b = noiseImage(200, 150, 2);
    cv::GaussianBlur(a, a, {0, 0}, 2);
    cv::GaussianBlur(b, b, {0, 0}, 2);
    cv::normalize(a, a, 0, 255, cv::NORM_MINMAX);
    cv::normalize(b, b, 0, 255, cv::NORM_MINMAX);
    align::MutualInformation mi(a, 32, true);
    const double same = mi(asRender(a)), independent = mi(asRender(b));
    EXPECT_GT(same, 1.5);  // most of the photo's entropy (≈ 2–3 nats at 32 bins)
    // Independent images share only the histogram's small-sample bias.
    EXPECT_LT(independent, 0.1 * same);
    // A monotonic remapping keeps MI (the render need not look like the photo).
    cv::Mat inverted = 255 - a;
    EXPECT_NEAR(mi(asRender(inverted)), same, 0.05 * same);
    // A shift lowers it.
    cv::Mat shifted;
    cv::warpAffine(a, shifted, cv::Matx23d(1, 0, 3, 0, 1, 0), a.size(), cv::INTER_LINEAR, cv::BORDER_REFLECT);
    EXPECT_LT(mi(asRender(shifted)), 0.8 * same);
}

TEST(MutualInformation, OverlapOnlyIgnoresUncoveredPixels) {
    cv::Mat a = noiseImage(100, 100, 3);
    align::GeometricImage r = asRender(a);
    r.covered(cv::Rect(0, 0, 50, 100)) = 0;
    align::MutualInformation overlap(a, 16, false);
    align::MutualInformation frame(a, 16, true);
    // On the overlap the render equals the photo: MI is the entropy of that half.
    EXPECT_GT(overlap(r), frame(r));
}

TEST(MiRefine, EachUnknownMovesTheImageByAboutOnePixel) {
    model::Camera c = pinhole(400, 300, 500);
    c.t = {0, 0, 10};
    const double r = 250;
    const align::SceneDepth depth{10, 1};
    // Points on the axis and towards the image corner, at the scene depth and ± its spread.
    std::vector<Eigen::Vector3d> points;
    for (double z : {9.0, 10.0, 11.0})
        for (double corner : {0.0, 1.0}) points.push_back({corner * 200.0 / 500 * z, corner * 150.0 / 500 * z, z - 10});
    for (int k = 0; k < 7; ++k) {
        double x[7] = {0, 0, 0, 0, 0, 0, 0};
        x[k] = 1;
        const model::Camera moved = align::perturbedCamera(c, x, c.fx, r, depth);
        double shift = 0, shiftAtDepth = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const double s = (*moved.project(points[i]) - *c.project(points[i])).norm();
            shift = std::max(shift, s);
            if (i == 2 || (k == 5 && i == 3)) shiftAtDepth = std::max(shiftAtDepth, s);
        }
        EXPECT_GT(shift, 0.5) << "unknown " << k;
        // The orbit turns about the point on the axis, so points off the axis at the scene depth
        // move a little too (second order in the field angle: 1.6 px at this corner).
        EXPECT_LT(shift, k == 3 || k == 4 ? 3.0 : 1.6) << "unknown " << k;
        // Orbit and dolly zoom leave the scene depth's point on the axis where it was (the dolly
        // every point at that depth).
        if (k >= 3 && k <= 5) {
            EXPECT_LT(shiftAtDepth, 0.05) << "unknown " << k;
        }
    }
    const double zero[7] = {0, 0, 0, 0, 0, 0, 0};
    const model::Camera same = align::perturbedCamera(c, zero, c.fx, r, depth);
    EXPECT_LT((same.R - c.R).norm() + (same.t - c.t).norm(), 1e-12);
}

namespace {
lab::AlignExperimentSpec smallSyntheticSpec() {
    lab::AlignExperimentSpec spec;
    spec.starts = 3;
    spec.syntheticWidth = 640;
    spec.syntheticHeight = 480;
    spec.refine.levels = {160, 320, 640};
    return spec;
}
}  // namespace

TEST(MiRefine, RecoversTheCameraOfASyntheticPhotoFromTheIssuesPerturbation) {
    test::TempDir dir("relume-mi");
    const auto spec = smallSyntheticSpec();
    auto r = lab::runSyntheticAlignment(test::dataPath("meshes/bunny/bun_zipper_res4.ply"), dir / "acq", spec);
    ASSERT_TRUE(r) << r.error().message;
    for (const auto& t : r->trials) {
        EXPECT_TRUE(t.converged) << "start " << t.start;
        EXPECT_GT(t.startPx, 10) << "start " << t.start;  // the perturbation is real
        EXPECT_LT(t.finalPx, 0.5) << "start " << t.start << " from " << t.startPx << " px";
        EXPECT_GT(t.miAfter, t.miBefore);
    }
}

TEST(MiRefine, RefusesAStartThatDoesNotSeeTheMesh) {
    auto loaded = io::loadMesh(test::dataPath("meshes/bunny/bun_zipper_res4.ply"));
    ASSERT_TRUE(loaded);
    const align::VertexOcclusion occlusion = align::computeOcclusion(loaded->mesh, {16, 256});
    model::Camera c = pinhole(320, 240, 400);
    c.t = {0, 0, -5};  // the mesh is behind the camera
    cv::Mat photo(240, 320, CV_8U, cv::Scalar(100));
    auto r = align::refineByMutualInformation(loaded->mesh, occlusion, photo, c);
    ASSERT_FALSE(r);
    EXPECT_NE(r.error().message.find("does not appear in the photo"), std::string::npos) << r.error().message;
    cv::Mat wrongSize(100, 100, CV_8U, cv::Scalar(0));
    auto s = align::refineByMutualInformation(loaded->mesh, occlusion, wrongSize, c);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("320×240"), std::string::npos) << s.error().message;
}

TEST(MiRefine, AStartTooFarOffIsReportedNotConvergedAndKeepsTheStart) {
    test::TempDir dir("relume-mi-far");
    auto spec = smallSyntheticSpec();
    spec.starts = 1;
    spec.perturbation = {25, 0.3, 0.3};  // far outside what MI can recover
    spec.refine.levels = {160, 320};
    auto r = lab::runSyntheticAlignment(test::dataPath("meshes/bunny/bun_zipper_res4.ply"), dir / "acq", spec);
    ASSERT_TRUE(r) << r.error().message;
    const auto& t = r->trials.front();
    if (!t.converged) {
        EXPECT_DOUBLE_EQ(t.finalPx, t.startPx);  // the start camera came back unchanged
    } else {
        EXPECT_LT(t.finalPx, 2.0) << "a refinement that claims convergence must be right";
    }
}

TEST(Overlay, DrawsTheSilhouetteWhereTheMeshIs) {
    auto loaded = io::loadMesh(test::dataPath("meshes/bunny/bun_zipper_res4.ply"));
    ASSERT_TRUE(loaded);
    model::Camera c = pinhole(320, 240, 600);
    const auto b = model::bounds(loaded->mesh);
    c.t = -b.center().cast<double>() + Eigen::Vector3d(0, 0, 3 * b.diagonal());
    cv::Mat photo(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
    const cv::Mat out = align::drawMeshOverlay(photo, loaded->mesh, c, 1);
    cv::Mat green;
    cv::inRange(out, cv::Scalar(0, 200, 0), cv::Scalar(100, 255, 100), green);
    const int drawn = cv::countNonZero(green);
    EXPECT_GT(drawn, 100);
    // Nothing is drawn far from the mesh: the left and right tenths of the frame stay black.
    EXPECT_EQ(cv::countNonZero(green(cv::Rect(0, 0, 32, 240))), 0);
    EXPECT_EQ(cv::countNonZero(green(cv::Rect(288, 0, 32, 240))), 0);
}
