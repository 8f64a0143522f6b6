// Relief: photometric stereo on rendered Lambertian photos, Frankot–Chellappa integration of an
// analytic normal map, and the relief mesh's camera and winding conventions.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "relief/normal_integration.h"
#include "relief/photometric_stereo.h"
#include "relief/relief_mesh.h"

namespace relume::relief {
namespace {

constexpr double kPi = std::numbers::pi;

// Lights in the lp frame spread over azimuth (golden angle) and elevations 25°..75°.
std::vector<Eigen::Vector3d> domeLights(int count) {
    std::vector<Eigen::Vector3d> lights;
    for (int i = 0; i < count; ++i) {
        const double azimuth = i * kPi * (3.0 - std::sqrt(5.0));
        const double elevation = (25.0 + 50.0 * (i + 0.5) / count) * kPi / 180.0;
        lights.emplace_back(std::cos(elevation) * std::cos(azimuth),
                            std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
    }
    return lights;
}

// A hemisphere bulging towards the camera on a flat background, in the lp frame (y up).
struct Scene {
    cv::Mat normals;  // CV_32FC3 ground truth
    cv::Mat albedo;   // CV_32FC3
};

Scene hemisphereScene(int width, int height) {
    Scene s{cv::Mat(height, width, CV_32FC3), cv::Mat(height, width, CV_32FC3)};
    const double cx = (width - 1) / 2.0, cy = (height - 1) / 2.0;
    const double radius = 0.45 * std::min(width, height);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double nx = (x - cx) / radius, ny = -(y - cy) / radius;  // y up
            const double r2 = nx * nx + ny * ny;
            const bool onSphere = r2 < 1.0;
            const double nz = onSphere ? std::sqrt(1.0 - r2) : 1.0;
            s.normals.at<cv::Vec3f>(y, x) = onSphere ? cv::Vec3f(nx, ny, nz) : cv::Vec3f(0, 0, 1);
            // Albedo varying over the image, different per channel.
            s.albedo.at<cv::Vec3f>(y, x) =
                cv::Vec3f(0.3f + 0.5f * x / width, 0.6f, 0.2f + 0.6f * y / height);
        }
    return s;
}

std::vector<cv::Mat> renderLambertian(const Scene& s, const std::vector<Eigen::Vector3d>& lights) {
    std::vector<cv::Mat> images;
    for (const auto& l : lights) {
        cv::Mat img(s.normals.size(), CV_32FC3);
        for (int y = 0; y < img.rows; ++y)
            for (int x = 0; x < img.cols; ++x) {
                const cv::Vec3f n = s.normals.at<cv::Vec3f>(y, x);
                const float shade = std::max(0.0f, static_cast<float>(n[0] * l.x() + n[1] * l.y() +
                                                                      n[2] * l.z()));
                img.at<cv::Vec3f>(y, x) = s.albedo.at<cv::Vec3f>(y, x) * shade;
            }
        images.push_back(img);
    }
    return images;
}

double angleDegrees(const cv::Vec3f& a, const cv::Vec3f& b) {
    const double c = std::clamp(static_cast<double>(a.dot(b)) / (cv::norm(a) * cv::norm(b)), -1.0,
                                1.0);
    return std::acos(c) * 180.0 / kPi;
}

// Counts of lights behind each pixel's true normal (attached shadows).
int shadowedLights(const cv::Vec3f& n, const std::vector<Eigen::Vector3d>& lights) {
    int count = 0;
    for (const auto& l : lights) count += n[0] * l.x() + n[1] * l.y() + n[2] * l.z() <= 0;
    return count;
}

struct Accuracy {
    double meanAngle = 0, maxAngle = 0, meanAlbedoError = 0;
    int pixels = 0, invalid = 0;
    int shadowed = 0;  // measured pixels with at least one light behind them
};

// Over the pixels whose shadows fit in the trimmed darkest fraction: there the Lambertian model
// holds for all kept observations and the estimate should be exact up to float rounding.
Accuracy measure(const NormalMap& map, const Scene& s, const std::vector<Eigen::Vector3d>& lights,
                 int maxShadowed) {
    Accuracy a;
    for (int y = 0; y < s.normals.rows; ++y)
        for (int x = 0; x < s.normals.cols; ++x) {
            const cv::Vec3f truth = s.normals.at<cv::Vec3f>(y, x);
            const int shadows = shadowedLights(truth, lights);
            if (shadows > maxShadowed) continue;
            ++a.pixels;
            a.shadowed += shadows > 0;
            if (!map.valid.at<std::uint8_t>(y, x)) {
                ++a.invalid;
                continue;
            }
            const double angle = angleDegrees(map.normals.at<cv::Vec3f>(y, x), truth);
            a.meanAngle += angle;
            a.maxAngle = std::max(a.maxAngle, angle);
            const cv::Vec3f albedo = map.albedo.at<cv::Vec3f>(y, x);
            const cv::Vec3f trueAlbedo = s.albedo.at<cv::Vec3f>(y, x);
            for (int c = 0; c < 3; ++c)
                a.meanAlbedoError += std::abs(albedo[c] / trueAlbedo[c] - 1.0) / 3.0;
        }
    const int valid = a.pixels - a.invalid;
    if (valid > 0) {
        a.meanAngle /= valid;
        a.meanAlbedoError /= valid;
    }
    return a;
}

TEST(PhotometricStereo, RecoversHemisphereNormalsAndAlbedo) {
    const Scene scene = hemisphereScene(96, 80);
    const auto lights = domeLights(16);
    const auto images = renderLambertian(scene, lights);
    const PhotometricStereoOptions options;  // drops the darkest 4 and the brightest 1 of 16
    auto map = estimateNormals(images, lights, options);
    ASSERT_TRUE(map) << map.error().message;
    ASSERT_EQ(map->normals.type(), CV_32FC3);
    ASSERT_EQ(map->albedo.type(), CV_32FC3);
    ASSERT_EQ(map->valid.type(), CV_8U);

    const Accuracy a = measure(*map, scene, lights, 4);
    // The measured set must be most of the image, and it includes shadowed pixels.
    EXPECT_GT(a.pixels, 0.8 * scene.normals.total());
    EXPECT_GT(a.shadowed, 500);
    EXPECT_EQ(a.invalid, 0);
    EXPECT_LT(a.meanAngle, 1.0);
    EXPECT_LT(a.meanAlbedoError, 0.01);
    RecordProperty("mean_angle_deg", std::to_string(a.meanAngle));

    // Over the whole hemisphere, rim included (where more lights are shadowed than trimmed), the
    // estimate degrades gracefully rather than breaking.
    const Accuracy all = measure(*map, scene, lights, static_cast<int>(lights.size()));
    EXPECT_LT(all.meanAngle, 3.0);
    std::printf("  exact-model pixels %d: mean %.4f max %.4f deg, albedo %.5f; all valid pixels "
                "%d (invalid %d): mean %.3f max %.2f deg\n",
                a.pixels, a.meanAngle, a.maxAngle, a.meanAlbedoError, all.pixels - all.invalid,
                all.invalid, all.meanAngle, all.maxAngle);

    // Lp frame: on the right of the sphere n.x > 0, at the top (small rows) n.y > 0.
    const cv::Vec3f right = map->normals.at<cv::Vec3f>(40, 70);
    const cv::Vec3f top = map->normals.at<cv::Vec3f>(15, 48);
    EXPECT_GT(right[0], 0.5f);
    EXPECT_GT(top[1], 0.5f);
}

TEST(PhotometricStereo, ToleratesHighlights) {
    const Scene scene = hemisphereScene(96, 80);
    const auto lights = domeLights(20);
    auto images = renderLambertian(scene, lights);
    // Per pixel, 2 of the 20 observations (10%) become specular highlights far above diffuse.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> boost(1.5f, 4.0f);
    for (int y = 0; y < scene.normals.rows; ++y)
        for (int x = 0; x < scene.normals.cols; ++x) {
            std::vector<int> order(lights.size());
            for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
            std::shuffle(order.begin(), order.end(), rng);
            for (int k = 0; k < 2; ++k) {
                const float b = boost(rng);
                images[order[k]].at<cv::Vec3f>(y, x) += cv::Vec3f(b, b, b);
            }
        }
    auto map = estimateNormals(images, lights);
    ASSERT_TRUE(map) << map.error().message;
    const Accuracy a = measure(*map, scene, lights, 5);
    EXPECT_GT(a.pixels, 0.8 * scene.normals.total());
    EXPECT_LT(a.meanAngle, 3.0);
    EXPECT_LT(a.meanAlbedoError, 0.03);

    // Without trimming the brightest, the same highlights visibly corrupt the normals.
    PhotometricStereoOptions noTrim;
    noTrim.dropBrightest = 0;
    auto naive = estimateNormals(images, lights, noTrim);
    ASSERT_TRUE(naive);
    const Accuracy b = measure(*naive, scene, lights, 5);
    EXPECT_GT(b.meanAngle, 3.0 * a.meanAngle);
    std::printf("  with highlights: trimmed mean %.4f max %.3f deg, albedo %.5f; untrimmed "
                "mean %.2f deg\n",
                a.meanAngle, a.maxAngle, a.meanAlbedoError, b.meanAngle);
}

TEST(PhotometricStereo, ReportsProgressAndUsesThreads) {
    const Scene scene = hemisphereScene(40, 64);
    const auto lights = domeLights(8);
    const auto images = renderLambertian(scene, lights);
    std::vector<double> fractions;
    Job job([&](double f, const std::string&) { fractions.push_back(f); }, nullptr, 3);
    auto threaded = estimateNormals(images, lights, {}, job);
    auto single = estimateNormals(images, lights, {}, Job({}, nullptr, 1));
    ASSERT_TRUE(threaded && single);
    ASSERT_FALSE(fractions.empty());
    EXPECT_DOUBLE_EQ(fractions.back(), 1.0);
    for (std::size_t i = 1; i < fractions.size(); ++i) EXPECT_GE(fractions[i], fractions[i - 1]);
    EXPECT_EQ(cv::norm(threaded->normals, single->normals, cv::NORM_INF), 0.0);
}

TEST(PhotometricStereo, CancelStopsTheSolve) {
    const Scene scene = hemisphereScene(32, 32);
    const auto lights = domeLights(6);
    const auto images = renderLambertian(scene, lights);
    std::atomic<bool> cancel{true};
    EXPECT_THROW((void)estimateNormals(images, lights, {}, Job({}, &cancel, 2)), Cancelled);
}

TEST(PhotometricStereo, FailsClearly) {
    const Scene scene = hemisphereScene(16, 16);
    const auto lights = domeLights(6);
    const auto images = renderLambertian(scene, lights);

    auto two = estimateNormals({images[0], images[1]}, {lights[0], lights[1]});
    ASSERT_FALSE(two);
    EXPECT_NE(two.error().message.find("at least 3"), std::string::npos) << two.error().message;

    const std::vector<Eigen::Vector3d> fiveLights(lights.begin(), lights.begin() + 5);
    auto mismatch = estimateNormals(images, fiveLights);
    ASSERT_FALSE(mismatch);
    EXPECT_NE(mismatch.error().message.find("light"), std::string::npos);

    auto sized = images;
    sized[3] = cv::Mat(8, 16, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
    auto size = estimateNormals(sized, lights);
    ASSERT_FALSE(size);
    EXPECT_NE(size.error().message.find("photo 3"), std::string::npos) << size.error().message;

    // All lights in one plane through the camera axis (here the x-z plane).
    std::vector<Eigen::Vector3d> coplanar;
    for (int i = 0; i < 6; ++i) {
        const double a = (30.0 + 20.0 * i) * kPi / 180.0;
        coplanar.emplace_back(std::cos(a), 0.0, std::sin(a));
    }
    auto flat = estimateNormals(images, coplanar);
    ASSERT_FALSE(flat);
    EXPECT_NE(flat.error().message.find("coplanar"), std::string::npos) << flat.error().message;

    // A ring of lights at one elevation is not coplanar (the plane misses the origin): accepted.
    std::vector<Eigen::Vector3d> ring;
    for (int i = 0; i < 6; ++i) {
        const double az = i * kPi / 3.0, el = 30.0 * kPi / 180.0;
        ring.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    EXPECT_TRUE(estimateNormals(images, ring));
}

// ~60 photos of 500x500 on 2 threads should take a couple of seconds at most. Run with
// --gtest_also_run_disabled_tests; it needs ~200 MB and is too slow for every build.
TEST(PhotometricStereo, DISABLED_Timing60x500x500) {
    const Scene scene = hemisphereScene(500, 500);
    const auto lights = domeLights(60);
    const auto images = renderLambertian(scene, lights);
    const auto start = std::chrono::steady_clock::now();
    auto map = estimateNormals(images, lights, {}, Job({}, nullptr, 2));
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ASSERT_TRUE(map);
    const Accuracy a = measure(*map, scene, lights, 15);
    std::printf("  60 x 500x500 on 2 threads: %.3f s, %d pixels, mean error %.4f deg\n", seconds,
                a.pixels - a.invalid, a.meanAngle);
    EXPECT_LT(a.meanAngle, 1.0);
    EXPECT_LT(seconds, 3.0);
}

// lp-frame normals of the height field h(x, row), h positive towards the camera.
cv::Mat normalsOfHeights(const cv::Mat& dhdx, const cv::Mat& dhdrow) {
    cv::Mat n(dhdx.size(), CV_32FC3);
    for (int y = 0; y < n.rows; ++y)
        for (int x = 0; x < n.cols; ++x) {
            // Surface z = h(x, y_up): normal ∝ (−∂h/∂x, −∂h/∂y_up, 1) = (−∂h/∂x, +∂h/∂row, 1).
            cv::Vec3f v(-dhdx.at<float>(y, x), dhdrow.at<float>(y, x), 1.0f);
            n.at<cv::Vec3f>(y, x) = v / static_cast<float>(cv::norm(v));
        }
    return n;
}

// Max and RMS of (a − b) after removing the mean difference, relative to b's range.
std::pair<double, double> relativeError(const cv::Mat& a, const cv::Mat& b) {
    cv::Mat d = a - b;
    d -= cv::mean(d)[0];
    double lo, hi;
    cv::minMaxLoc(b, &lo, &hi);
    return {cv::norm(d, cv::NORM_INF) / (hi - lo),
            cv::norm(d, cv::NORM_L2) / std::sqrt(static_cast<double>(d.total())) / (hi - lo)};
}

TEST(NormalIntegration, SphereCapBulgesTowardsTheCamera) {
    const int width = 150, height = 110;  // not square, so swapped axes would show
    const double cx = 70.0, cy = 58.0, R = 70.0, capRadius = 45.0;
    const double base = std::sqrt(R * R - capRadius * capRadius);
    cv::Mat h(height, width, CV_32F), hx(height, width, CV_32F), hy(height, width, CV_32F);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double dx = x - cx, dy = y - cy, r2 = dx * dx + dy * dy;
            const bool inside = r2 < capRadius * capRadius;
            const double z = inside ? std::sqrt(R * R - r2) : base;
            h.at<float>(y, x) = static_cast<float>(z - base);
            hx.at<float>(y, x) = inside ? static_cast<float>(-dx / z) : 0.0f;
            hy.at<float>(y, x) = inside ? static_cast<float>(-dy / z) : 0.0f;
        }
    const cv::Mat normals = normalsOfHeights(hx, hy);
    const cv::Mat valid(height, width, CV_8U, cv::Scalar(255));
    const cv::Mat z = integrateNormals(normals, valid);
    ASSERT_EQ(z.type(), CV_32F);
    ASSERT_EQ(z.size(), normals.size());
    EXPECT_NEAR(cv::mean(z)[0], 0.0, 1e-4);

    const auto [maxErr, rmsErr] = relativeError(z, h);
    std::printf("  sphere cap (range %.2f px): max error %.2f%%, rms %.2f%% of the range\n",
                R - base, 100 * maxErr, 100 * rmsErr);
    EXPECT_LT(maxErr, 0.05);
    EXPECT_LT(rmsErr, 0.02);
    // Towards the camera in the middle, relative to the flat surround.
    EXPECT_GT(z.at<float>(58, 70) - z.at<float>(5, 5), 0.9 * (R - base));
}

TEST(NormalIntegration, RampsHaveTheRightSigns) {
    const int width = 64, height = 48;
    cv::Mat zero(height, width, CV_32F, cv::Scalar(0)), slope(height, width, CV_32F,
                                                               cv::Scalar(0.3));
    // Rising to the right: heights grow with x.
    cv::Mat zx = integrateNormals(normalsOfHeights(slope, zero), cv::Mat());
    EXPECT_GT(zx.at<float>(24, 60) - zx.at<float>(24, 3), 0.9 * 0.3 * 57);
    // Rising upwards in the image (lp y up): heights grow towards row 0.
    cv::Mat up(height, width, CV_32F, cv::Scalar(-0.3));  // ∂h/∂row < 0
    cv::Mat zy = integrateNormals(normalsOfHeights(zero, up), cv::Mat());
    EXPECT_GT(zy.at<float>(3, 30) - zy.at<float>(44, 30), 0.9 * 0.3 * 41);
    // And that is what an lp normal tilted up (+y) means.
    EXPECT_LT(normalsOfHeights(zero, up).at<cv::Vec3f>(0, 0)[1], 0.0f);
}

TEST(NormalIntegration, InvalidPixelsAreIgnoredAndMeanIsZeroOverValid) {
    const int width = 60, height = 40;
    cv::Mat normals(height, width, CV_32FC3, cv::Scalar(0, 0, 1));
    cv::Mat valid(height, width, CV_8U, cv::Scalar(255));
    // Garbage (grazing, even NaN) normals under the mask must not leak into the result.
    normals(cv::Rect(10, 10, 8, 8)).setTo(cv::Scalar(1, 0, 0));
    normals.at<cv::Vec3f>(30, 40) = cv::Vec3f(NAN, NAN, NAN);
    valid(cv::Rect(10, 10, 8, 8)).setTo(0);
    valid.at<std::uint8_t>(30, 40) = 0;
    const cv::Mat z = integrateNormals(normals, valid);
    EXPECT_LT(cv::norm(z, cv::NORM_INF), 1e-4);
    EXPECT_NEAR(cv::mean(z, valid)[0], 0.0, 1e-6);
}

TEST(NormalIntegration, AwkwardSizesStayFast) {
    // 997 is prime: without padding to a smooth DFT size this would be O(N²) per row.
    const cv::Mat normals(13, 997, CV_32FC3, cv::Scalar(0, 0, 1));
    const auto start = std::chrono::steady_clock::now();
    const cv::Mat z = integrateNormals(normals, cv::Mat());
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    EXPECT_EQ(z.size(), normals.size());
    EXPECT_LT(seconds, 1.0);
}

std::vector<int> expectedSamples(int size, int step) {
    std::vector<int> s;
    for (int i = 0; i < size; i += step) s.push_back(i);
    if (s.back() != size - 1) s.push_back(size - 1);
    return s;
}

TEST(ReliefMesh, VerticesProjectOntoTheirPixels) {
    const int width = 37, height = 23;
    cv::Mat h(height, width, CV_32F);
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            h.at<float>(y, x) = static_cast<float>(20.0 * std::sin(0.3 * x) * std::cos(0.2 * y));
    for (int step : {1, 4}) {
        const Relief r = buildReliefMesh(h, cv::Mat(), step);
        const model::Camera& cam = r.camera;
        const double D = 100.0 * width;
        EXPECT_EQ(cam.width, width);
        EXPECT_EQ(cam.height, height);
        EXPECT_DOUBLE_EQ(cam.fx, D);
        EXPECT_DOUBLE_EQ(cam.fy, D);
        EXPECT_DOUBLE_EQ(cam.cx, (width - 1) / 2.0);
        EXPECT_DOUBLE_EQ(cam.cy, (height - 1) / 2.0);
        EXPECT_TRUE(cam.R.isIdentity());
        EXPECT_EQ(cam.t, Eigen::Vector3d(0, 0, D));

        const auto us = expectedSamples(width, step), vs = expectedSamples(height, step);
        ASSERT_EQ(r.mesh.vertexCount(), us.size() * vs.size()) << "step " << step;
        ASSERT_EQ(r.mesh.normals.size(), r.mesh.vertexCount());
        EXPECT_EQ(r.mesh.triangles.size(), 2 * (us.size() - 1) * (vs.size() - 1));
        double worst = 0;
        std::size_t i = 0;
        for (int v : vs)
            for (int u : us) {
                const Eigen::Vector3d X = r.mesh.positions[i++].cast<double>();
                const Eigen::Vector3d c = cam.R * X + cam.t;
                const double pu = cam.fx * c.x() / c.z() + cam.cx;
                const double pv = cam.fy * c.y() / c.z() + cam.cy;
                worst = std::max({worst, std::abs(pu - u), std::abs(pv - v)});
                EXPECT_NEAR(X.z(), -h.at<float>(v, u), 1e-4);
            }
        EXPECT_LT(worst, 1e-3) << "step " << step;
    }
}

TEST(ReliefMesh, FlatFieldFacesTheCamera) {
    const cv::Mat flat(20, 30, CV_32F, cv::Scalar(0));
    const cv::Mat lpNormals(20, 30, CV_32FC3, cv::Scalar(0, 0, 1));
    for (bool given : {false, true}) {
        const Relief r = buildReliefMesh(flat, given ? lpNormals : cv::Mat(), 3);
        const Eigen::Vector3f C = r.camera.center().cast<float>();
        EXPECT_TRUE(C.isApprox(Eigen::Vector3f(0, 0, -3000)));
        for (std::size_t i = 0; i < r.mesh.vertexCount(); ++i) {
            const model::Vec3f& n = r.mesh.normals[i];
            EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
            EXPECT_GT(n.dot(C - r.mesh.positions[i]), 0.0f) << "vertex " << i;
        }
        // The winding itself, not just the normals: every face turns towards the camera.
        for (const auto& t : r.mesh.triangles) {
            const auto& p = r.mesh.positions;
            const model::Vec3f fn = (p[t[1]] - p[t[0]]).cross(p[t[2]] - p[t[0]]);
            EXPECT_GT(fn.dot(C - p[t[0]]), 0.0f);
        }
    }
}

TEST(ReliefMesh, LpNormalsBecomeWorldNormals) {
    const cv::Mat flat(5, 6, CV_32F, cv::Scalar(0));
    // Tilted right and up in the lp frame.
    const cv::Vec3f lp = cv::Vec3f(0.3f, 0.4f, std::sqrt(1.0f - 0.25f));
    const cv::Mat normals(5, 6, CV_32FC3, cv::Scalar(lp[0], lp[1], lp[2]));
    const Relief r = buildReliefMesh(flat, normals, 1);
    for (const auto& n : r.mesh.normals)
        EXPECT_TRUE(n.isApprox(model::Vec3f(lp[0], -lp[1], -lp[2]), 1e-6f));
}

TEST(ReliefMesh, ComputedNormalsMatchTheHeightSlope) {
    // A ramp rising to the right (towards the camera): its surface faces left, i.e. the world
    // normal has negative x, as does the lp normal (−∂h/∂x) converted by (x, −y, −z).
    cv::Mat ramp(10, 12, CV_32F);
    for (int y = 0; y < 10; ++y)
        for (int x = 0; x < 12; ++x) ramp.at<float>(y, x) = 0.5f * x;
    const Relief r = buildReliefMesh(ramp, cv::Mat(), 1);
    const model::Vec3f n = r.mesh.normals[5 * 12 + 6];
    const model::Vec3f expected = model::Vec3f(-0.5f, 0.0f, -1.0f).normalized();
    EXPECT_TRUE(n.isApprox(expected, 1e-2f)) << n.transpose();
}

}  // namespace
}  // namespace relume::relief
