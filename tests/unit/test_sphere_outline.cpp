#include "calib/sphere_outline.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "io/image_io.h"
#include "model/mesh.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"
#include "support/test_support.h"

using namespace relume;
using calib::SphereOutline;

namespace {

// A chrome sphere alone in the frame, rendered with the project's synthetic photo renderer, and
// the exact outline of its image.
struct SphereScene {
    cv::Mat photo;  // linear RGB float, 8-bit-like noise added
    SphereOutline truth;
};

// The true outline: the sphere's silhouette is the cone of rays tangent to it, a conic in the
// image, (d·C)² = (|C|² − ρ²)|d|² for the ray d = K⁻¹(u, v, 1) and the sphere centre C (camera
// frame). Points on it are found exactly, by intersecting rays from the projected sphere centre
// with that conic (a quadratic in the distance along the ray); the truth is fitOutline's ellipse
// through 720 of them (exact for exact conic points; the fit itself is checked in FitOutline
// tests). The renderer samples pixel centres, so its image is this conic's inside, aliased.
SphereOutline exactOutline(const model::Camera& cam, const synth::Sphere& sphere) {
    const Eigen::Vector3d c = cam.toCamera(sphere.center);
    Eigen::Matrix3d K;
    K << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1;
    const Eigen::Matrix3d Kinv = K.inverse();
    const Eigen::Matrix3d M = c * c.transpose() - (c.squaredNorm() - sphere.radius * sphere.radius) * Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d Q = Kinv.transpose() * M * Kinv;
    const Eigen::Vector2d p0 = *cam.projectCamera(c);
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < 720; ++i) {
        const double t = 2 * std::numbers::pi * i / 720;
        const Eigen::Vector3d a(p0.x(), p0.y(), 1), d(std::cos(t), std::sin(t), 0);
        // (a + s d)ᵀ Q (a + s d) = 0; the centre's projection is inside (negative side).
        const double qa = d.dot(Q * d), qb = 2 * a.dot(Q * d), qc = a.dot(Q * a);
        const double s = (-qb - std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
        const double s2 = (-qb + std::sqrt(qb * qb - 4 * qa * qc)) / (2 * qa);
        pts.push_back(p0 + std::max(s, s2) * d.head<2>());
    }
    auto fit = calib::fitOutline(pts, true);
    EXPECT_TRUE(fit.has_value());
    EXPECT_LT(fit->rimResidual, 1e-6);
    return *fit;
}

// A sphere whose image centre is near (u, v) with an image radius of about `radiusPx`.
SphereScene renderSphere(int width, int height, double u, double v, double radiusPx, unsigned seed,
                         double noiseSigma = 0.5 / 255) {
    const auto cam = synth::lookAtCamera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, width, height, 50);
    const double depth = 5;
    const Eigen::Vector3d camPoint((u - cam.cx) / cam.fx * depth, (v - cam.cy) / cam.fy * depth, depth);
    synth::Sphere sphere{cam.R.transpose() * (camPoint - cam.t), radiusPx / cam.fy * depth};
    synth::SyntheticPhotoOptions options;
    options.sphere = sphere;
    const Eigen::Vector3d light = Eigen::Vector3d(0.3, 0.5, 1.0).normalized();
    SphereScene scene;
    scene.photo = synth::renderSyntheticPhoto(model::Mesh{}, synth::LambertGgxMaterial({}), cam, light, options);
    if (noiseSigma > 0) {
        // Noise like an 8-bit photo's, added to the linear values (harsher than the same σ in
        // sRGB code values, which shrinks by ~12× near black).
        cv::Mat noise(scene.photo.size(), CV_32FC3);
        cv::RNG rng(seed);
        rng.fill(noise, cv::RNG::NORMAL, 0.0, noiseSigma);
        scene.photo += noise;
    }
    scene.truth = exactOutline(cam, sphere);
    return scene;
}

void expectMatches(const SphereOutline& found, const SphereOutline& truth, double tol, const char* what) {
    const double dc = (found.center - truth.center).norm();
    const double dr = found.radius - truth.radius;
    std::printf("    %s: centre error %.3f px, radius error %+.3f px (r %.1f, a-b %.2f, %s, rim rms %.3f, "
                "%d rays)\n",
                what, dc, dr, truth.radius, truth.a - truth.b, found.isEllipse ? "ellipse" : "circle",
                found.rimResidual, found.rimPoints);
    EXPECT_LT(dc, tol) << what;
    EXPECT_LT(std::abs(dr), tol) << what;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// fitOutline

TEST(FitOutline, CircleThroughThreePointsIsExact) {
    const Eigen::Vector2d c(10.5, -3.25);
    const double r = 7.0;
    std::vector<Eigen::Vector2d> pts;
    for (double t : {0.3, 2.0, 4.4}) pts.push_back(c + r * Eigen::Vector2d(std::cos(t), std::sin(t)));
    const auto fit = calib::fitOutline(pts, false);
    ASSERT_TRUE(fit.has_value()) << fit.error().message;
    EXPECT_FALSE(fit->isEllipse);
    EXPECT_NEAR(fit->center.x(), c.x(), 1e-9);
    EXPECT_NEAR(fit->center.y(), c.y(), 1e-9);
    EXPECT_NEAR(fit->radius, r, 1e-9);
    EXPECT_NEAR(fit->a, r, 1e-9);
    EXPECT_NEAR(fit->b, r, 1e-9);
    EXPECT_EQ(fit->rimPoints, 3);
}

TEST(FitOutline, CircleFromManyNoisyPointsIsLeastSquares) {
    // A short arc (a quarter circle) with noise: the geometric fit is unbiased where the algebraic
    // one shrinks the circle.
    const Eigen::Vector2d c(2500.0, 1700.0);
    const double r = 180.0;
    cv::RNG rng(3);
    std::vector<Eigen::Vector2d> pts;
    for (int i = 0; i < 400; ++i) {
        const double t = 0.5 * std::numbers::pi * i / 399;
        pts.push_back(c + (r + rng.gaussian(0.3)) * Eigen::Vector2d(std::cos(t), std::sin(t)));
    }
    const auto fit = calib::fitOutline(pts, false);
    ASSERT_TRUE(fit.has_value()) << fit.error().message;
    EXPECT_LT((fit->center - c).norm(), 0.3);
    EXPECT_NEAR(fit->radius, r, 0.3);
    EXPECT_NEAR(fit->rimResidual, 0.3, 0.05);
}

TEST(FitOutline, EllipseFromFiveAndMorePointsIsExact) {
    const Eigen::Vector2d c(320.25, 241.5);
    const double a = 50, b = 30, angle = 0.4;
    auto point = [&](double t) {
        const Eigen::Vector2d local(a * std::cos(t), b * std::sin(t));
        return Eigen::Vector2d(c.x() + std::cos(angle) * local.x() - std::sin(angle) * local.y(),
                               c.y() + std::sin(angle) * local.x() + std::cos(angle) * local.y());
    };
    for (int n : {5, 6, 40}) {
        std::vector<Eigen::Vector2d> pts;
        for (int i = 0; i < n; ++i) pts.push_back(point(0.2 + 2 * std::numbers::pi * i / n));
        const auto fit = calib::fitOutline(pts, true);
        ASSERT_TRUE(fit.has_value()) << fit.error().message;
        EXPECT_TRUE(fit->isEllipse);
        EXPECT_NEAR(fit->center.x(), c.x(), 1e-6) << n;
        EXPECT_NEAR(fit->center.y(), c.y(), 1e-6) << n;
        EXPECT_NEAR(fit->a, a, 1e-6) << n;
        EXPECT_NEAR(fit->b, b, 1e-6) << n;
        EXPECT_NEAR(fit->angle, angle, 1e-6) << n;
        EXPECT_NEAR(fit->radius, 0.5 * (a + b), 1e-6) << n;
        EXPECT_LT(fit->rimResidual, 1e-6) << n;
    }
    // A partial arc (a third of the ellipse) still determines it.
    std::vector<Eigen::Vector2d> arc;
    for (int i = 0; i < 12; ++i) arc.push_back(point(1.0 + 2.1 * i / 11));
    const auto fit = calib::fitOutline(arc, true);
    ASSERT_TRUE(fit.has_value());
    EXPECT_NEAR(fit->a, a, 1e-6);
    EXPECT_NEAR(fit->b, b, 1e-6);
}

TEST(FitOutline, RefusesTooFewDuplicateAndCollinearPoints) {
    const auto two = calib::fitOutline({{0, 0}, {10, 0}}, false);
    ASSERT_FALSE(two.has_value());
    EXPECT_NE(two.error().message.find("at least 3"), std::string::npos) << two.error().message;

    const auto four = calib::fitOutline({{0, 0}, {10, 0}, {0, 10}, {10, 10}}, true);
    ASSERT_FALSE(four.has_value());
    EXPECT_NE(four.error().message.find("at least 5"), std::string::npos) << four.error().message;

    const auto duplicate = calib::fitOutline({{0, 0}, {10, 0}, {10, 0}}, false);
    ASSERT_FALSE(duplicate.has_value());
    EXPECT_NE(duplicate.error().message.find("coincide"), std::string::npos) << duplicate.error().message;

    for (bool ellipse : {false, true}) {
        std::vector<Eigen::Vector2d> line;
        for (int i = 0; i < 6; ++i) line.push_back({100 + 3.0 * i, 50 + 2.0 * i});
        const auto collinear = calib::fitOutline(line, ellipse);
        ASSERT_FALSE(collinear.has_value());
        EXPECT_NE(collinear.error().message.find("straight line"), std::string::npos)
            << collinear.error().message;
    }
}

// ---------------------------------------------------------------------------------------------
// contains / drawOutlineMask

TEST(SphereOutline, ContainsCircleAndEllipse) {
    const auto circle = SphereOutline::circle({10, 20}, 5);
    EXPECT_TRUE(circle.contains({14.9, 20}));
    EXPECT_FALSE(circle.contains({15.1, 20}));
    EXPECT_TRUE(circle.contains({15.1, 20}, 0.2));
    EXPECT_FALSE(circle.contains({14.9, 20}, -0.2));

    SphereOutline e;
    e.center = {100, 100};
    e.a = 20;
    e.b = 10;
    e.angle = std::numbers::pi / 2;  // long axis along image y
    e.radius = 15;
    e.isEllipse = true;
    EXPECT_TRUE(e.contains({100, 119.5}));
    EXPECT_FALSE(e.contains({119.5, 100}));
    EXPECT_TRUE(e.contains({109.5, 100}));
    EXPECT_FALSE(e.contains({110.5, 100}));
    EXPECT_TRUE(e.contains({110.5, 100}, 1));
}

TEST(SphereOutline, MaskCoversTheSphereAndKeepsOtherContent) {
    const auto scene = renderSphere(320, 240, 150, 110, 30, 1, 0.0);
    const auto found = calib::detectSpheres(scene.photo);
    ASSERT_TRUE(found.has_value()) << found.error().message;
    ASSERT_EQ(found->size(), 1u);
    cv::Mat mask(scene.photo.size(), CV_8U, cv::Scalar(0));
    mask.at<std::uint8_t>(5, 5) = 7;
    calib::drawOutlineMask(mask, found->front(), 1.5);
    EXPECT_EQ(mask.at<std::uint8_t>(5, 5), 7);  // existing content kept
    int sphere = 0, covered = 0, masked = 0;
    for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) {
            const bool on = scene.photo.at<cv::Vec3f>(y, x)[0] > 0;
            const bool in = mask.at<std::uint8_t>(y, x) == 255;
            sphere += on;
            covered += on && in;
            masked += in;
            EXPECT_EQ(in, found->front().contains(Eigen::Vector2d(x, y), 1.5));
        }
    EXPECT_GT(sphere, 2500);
    EXPECT_EQ(covered, sphere);  // every sphere pixel is masked
    const double r = found->front().radius + 1.5;
    EXPECT_NEAR(masked, std::numbers::pi * r * r, 0.02 * std::numbers::pi * r * r);
}

// ---------------------------------------------------------------------------------------------
// detectSpheres on synthetic photos

TEST(DetectSpheres, FindsRenderedSpheresToAFractionOfAPixel) {
    struct Case {
        double u, v, radiusFraction;
    };
    // Centre, corners (perspective makes those ellipses), and radii of 4–8% of the width.
    const std::vector<Case> cases{{320, 240, 0.06}, {70, 62, 0.05}, {560, 410, 0.08},
                                  {580, 60, 0.04}, {75, 400, 0.07}, {200, 300, 0.045}};
    unsigned seed = 10;
    for (const auto& c : cases) {
        const auto scene = renderSphere(640, 480, c.u, c.v, c.radiusFraction * 640, seed++);
        const auto found = calib::detectSpheres(scene.photo);
        ASSERT_TRUE(found.has_value()) << found.error().message;
        ASSERT_EQ(found->size(), 1u);
        char what[64];
        std::snprintf(what, sizeof what, "640x480 at (%.0f, %.0f)", c.u, c.v);
        expectMatches(found->front(), scene.truth, 0.3, what);
    }
}

TEST(DetectSpheres, FindsASphereInALargePhoto) {
    for (const auto& [u, v, f] : std::vector<std::tuple<double, double, double>>{{2600, 300, 0.04}, {900, 1200, 0.07}}) {
        const auto scene = renderSphere(3000, 2000, u, v, f * 3000, 77);
        const auto found = calib::detectSpheres(scene.photo);
        ASSERT_TRUE(found.has_value()) << found.error().message;
        ASSERT_EQ(found->size(), 1u);
        char what[64];
        std::snprintf(what, sizeof what, "3000x2000 at (%.0f, %.0f)", u, v);
        expectMatches(found->front(), scene.truth, 0.3, what);
    }
}

TEST(DetectSpheres, FindsSeveralSpheresUpToTheLimit) {
    // The renderer draws one sphere; two renders on black add up to a photo with both.
    const auto a = renderSphere(640, 480, 180, 200, 40, 0, 0.0);
    const auto b = renderSphere(640, 480, 470, 300, 30, 0, 0.0);
    cv::Mat photo = a.photo + b.photo;
    cv::Mat noise(photo.size(), CV_32FC3);
    cv::RNG rng(4);
    rng.fill(noise, cv::RNG::NORMAL, 0.0, 0.5 / 255);
    photo += noise;
    const auto found = calib::detectSpheres(photo);
    ASSERT_TRUE(found.has_value()) << found.error().message;
    ASSERT_EQ(found->size(), 2u);
    for (const auto* truth : {&a.truth, &b.truth}) {
        const auto match = std::min_element(found->begin(), found->end(), [&](const auto& l, const auto& r) {
            return (l.center - truth->center).norm() < (r.center - truth->center).norm();
        });
        expectMatches(*match, *truth, 0.3, "one of two spheres");
    }
    calib::SphereDetectOptions one;
    one.maxSpheres = 1;
    const auto best = calib::detectSpheres(photo, one);
    ASSERT_TRUE(best.has_value()) << best.error().message;
    EXPECT_EQ(best->size(), 1u);
}

TEST(RefineOutline, RecoversFromARoughGuess) {
    const auto scene = renderSphere(640, 480, 300, 200, 40, 5);
    const auto rough = SphereOutline::circle(scene.truth.center + Eigen::Vector2d(4, -3), 0.85 * scene.truth.radius);
    const auto refined = calib::refineOutline(scene.photo, rough);
    ASSERT_TRUE(refined.has_value()) << refined.error().message;
    expectMatches(*refined, scene.truth, 0.3, "refined from a rough guess");
}

// ---------------------------------------------------------------------------------------------
// Failures

TEST(DetectSpheres, ExplainsWhyNothingWasFound) {
    const cv::Mat black(480, 640, CV_32FC3, cv::Scalar(0, 0, 0));
    const auto none = calib::detectSpheres(black);
    ASSERT_FALSE(none.has_value());
    EXPECT_NE(none.error().message.find("no sphere found"), std::string::npos) << none.error().message;

    const auto half = renderSphere(640, 480, 8, 240, 40, 2);
    const auto outside = calib::detectSpheres(half.photo);
    ASSERT_FALSE(outside.has_value());
    EXPECT_NE(outside.error().message.find("partly outside the frame"), std::string::npos)
        << outside.error().message;

    const auto tiny = renderSphere(640, 480, 320, 240, 5, 3);
    const auto small = calib::detectSpheres(tiny.photo);
    ASSERT_FALSE(small.has_value());
    EXPECT_NE(small.error().message.find("smaller than"), std::string::npos) << small.error().message;
}

// ---------------------------------------------------------------------------------------------
// A real chrome sphere

TEST(DetectSpheres, AgreesWithTheMaskOfARealChromeSphere) {
    const std::filesystem::path dir = test::dataPath("uw_psm/chrome");
    const auto photo = io::loadLinearImage(dir / "chrome.0.png");
    ASSERT_TRUE(photo.has_value()) << photo.error().message;
    const cv::Mat mask = cv::imread((dir / "chrome.mask.png").string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(mask.empty());

    // The mask's boundary: midpoints between horizontally or vertically adjacent pixels on either
    // side of it (pixel centres of boundary pixels would shrink the circle by half a pixel).
    std::vector<Eigen::Vector2d> boundary;
    for (int y = 0; y < mask.rows; ++y)
        for (int x = 0; x < mask.cols; ++x) {
            const bool in = mask.at<std::uint8_t>(y, x) > 127;
            if (x + 1 < mask.cols && in != (mask.at<std::uint8_t>(y, x + 1) > 127)) boundary.push_back({x + 0.5, y + 0.0});
            if (y + 1 < mask.rows && in != (mask.at<std::uint8_t>(y + 1, x) > 127)) boundary.push_back({x + 0.0, y + 0.5});
        }
    const auto reference = calib::fitOutline(boundary, false);
    ASSERT_TRUE(reference.has_value());

    // The ball fills 35% of the photo's height (the default limit allows 45%).
    const auto found = calib::detectSpheres(photo->rgb);
    ASSERT_TRUE(found.has_value()) << found.error().message;
    ASSERT_GE(found->size(), 1u);
    const auto& s = found->front();
    std::printf("    mask circle: centre (%.2f, %.2f), radius %.2f\n", reference->center.x(), reference->center.y(),
                reference->radius);
    std::printf("    detected:    centre (%.2f, %.2f), radius %.2f (%s, rim rms %.2f px, %d rays)\n", s.center.x(),
                s.center.y(), s.radius, s.isEllipse ? "ellipse" : "circle", s.rimResidual, s.rimPoints);
    EXPECT_LT((s.center - reference->center).norm(), 1.5);
    EXPECT_NEAR(s.radius, reference->radius, 1.5);
}
