// Chart detection, measurement and the fitted correction on synthetic chart photos with a known
// colour cast, written as 8-bit sRGB PNG files and read back the way a user's photo is.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "calib/chart_detection.h"
#include "calib/color_fit.h"
#include "io/image_io.h"
#include "pipeline/color_calibration.h"
#include "support/test_support.h"
#include "synth/color_chart_scene.h"

namespace relume {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using model::ColorFitSpace;
using model::ColorModel;

const calib::ChartReference& xrite() {
    static const calib::ChartReference r = *calib::chartReference("xrite");
    return r;
}

// A strong, not white-balanced camera response: green-heavy gains and a slight black offset.
synth::ChartSceneSpec greenCast() {
    synth::ChartSceneSpec spec;
    spec.cast = Eigen::DiagonalMatrix<double, 3>(0.35, 0.8, 0.25);
    spec.castOffset = Vector3d(0.004, 0.006, 0.003);
    return spec;
}

// The same with cross-talk between channels, which only the matrix model can undo.
synth::ChartSceneSpec crossTalkCast() {
    synth::ChartSceneSpec spec;
    spec.cast << 0.55, 0.15, 0.02, 0.10, 0.70, 0.08, 0.03, 0.20, 0.45;
    spec.castOffset = Vector3d(0.003, 0.004, 0.003);
    return spec;
}

std::filesystem::path writeScene(const test::TempDir& dir, const std::string& name, const synth::ChartSceneSpec& spec) {
    const auto path = dir.path() / (name + ".png");
    EXPECT_TRUE(io::writeSrgbPng(path, synth::renderChartScene(xrite(), spec)));
    return path;
}

// Where the corners of the four corner patches of the spec's chart are in its photo.
std::array<Vector2d, 4> patchAreaCorners(const synth::ChartSceneSpec& spec) {
    std::vector<cv::Point2f> box = {{0, 0}, {16.75f, 0}, {16.75f, 11.25f}, {0, 11.25f}}, seen;
    for (const auto& c : spec.corners) seen.emplace_back(static_cast<float>(c.x()), static_cast<float>(c.y()));
    const cv::Matx33d h(cv::getPerspectiveTransform(box, seen));
    std::array<Vector2d, 4> out;
    const Vector2d area[4] = {{0.25, 0.25}, {16.5, 0.25}, {16.5, 11.0}, {0.25, 11.0}};
    for (int k = 0; k < 4; ++k) {
        const cv::Vec3d q = h * cv::Vec3d(area[k].x(), area[k].y(), 1.0);
        out[k] = Vector2d(q[0] / q[2], q[1] / q[2]);
    }
    return out;
}

// mcc's chart box is accurate to a fraction of a patch; the patch means are what must be exact.
double chartUnit(const synth::ChartSceneSpec& spec) { return (spec.corners[1] - spec.corners[0]).norm() / 16.75; }

pipeline::ColorRequest request(ColorModel model, ColorFitSpace space = ColorFitSpace::Linear) {
    pipeline::ColorRequest r;
    r.model = model;
    r.space = space;
    return r;
}

TEST(ColorChart, DetectsAndCorrectsAGreenCastPerChannel) {
    test::TempDir dir;
    const auto spec = greenCast();
    auto report = pipeline::calibrateFromChart(writeScene(dir, "green", spec), request(ColorModel::Channel));
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_EQ(report->chart.method, "mcc");
    EXPECT_EQ(report->chart.orientation(), "upright");
    EXPECT_EQ(report->chart.usableCount(), 24);
    for (int k = 0; k < 4; ++k)
        EXPECT_LT((report->chart.corners[k] - spec.corners[k]).norm(), 0.5 * chartUnit(spec)) << "corner " << k;
    // Each patch's measured colour is the cast reference (the photo's truth), within 8-bit noise.
    for (int i = 0; i < 24; ++i) {
        const Vector3d truth = spec.cast * xrite().linear[i].cwiseMax(0.0).cwiseMin(1.0) + spec.castOffset;
        EXPECT_LT((report->chart.patches[i].linear - truth).cwiseAbs().maxCoeff(), 3e-3) << "patch " << i + 1;
    }
    const auto& c = report->fit.correction;
    EXPECT_GT(c.deltaEBefore, 15.0);
    EXPECT_LE(c.deltaEAfter, 1.0) << "before " << c.deltaEBefore;
    EXPECT_NEAR(c.matrix(0, 0), 1.0 / 0.35, 0.05 / 0.35);
    EXPECT_NEAR(c.matrix(2, 2), 1.0 / 0.25, 0.05 / 0.25);
    EXPECT_EQ(c.matrix(0, 1), 0.0f);
}

TEST(ColorChart, MatrixModelUndoesCrossTalkThatPerChannelCannot) {
    test::TempDir dir;
    const auto photo = writeScene(dir, "crosstalk", crossTalkCast());
    auto channel = pipeline::calibrateFromChart(photo, request(ColorModel::Channel));
    auto matrix = pipeline::calibrateFromChart(photo, request(ColorModel::Matrix));
    ASSERT_TRUE(channel) << channel.error().message;
    ASSERT_TRUE(matrix) << matrix.error().message;
    EXPECT_LE(matrix->fit.correction.deltaEAfter, 1.0);
    EXPECT_GT(channel->fit.correction.deltaEAfter, 2.0 * matrix->fit.correction.deltaEAfter);
    // The fit in Lab (ΔE76 least squares) lands as close in ΔE00.
    auto lab = pipeline::calibrateFromChart(photo, request(ColorModel::Matrix, ColorFitSpace::Lab));
    ASSERT_TRUE(lab) << lab.error().message;
    EXPECT_LE(lab->fit.correction.deltaEAfter, 1.0);
}

TEST(ColorChart, FindsThePatchOrderOfAnUpsideDownOrMirroredChart) {
    test::TempDir dir;
    const auto upright = greenCast();
    struct Case {
        std::string name;
        std::array<int, 4> order;  // which upright corner each printed corner lands on
        std::string orientation;
    };
    for (const Case& k : {Case{"rotated", {2, 3, 0, 1}, "rotated 180°"}, Case{"mirrored", {1, 0, 3, 2}, "upright, mirrored left-right"},
                         Case{"flipped", {3, 2, 1, 0}, "rotated 180°, mirrored left-right"}}) {
        auto spec = upright;
        for (int i = 0; i < 4; ++i) spec.corners[i] = upright.corners[k.order[i]];
        auto report = pipeline::calibrateFromChart(writeScene(dir, k.name, spec), request(ColorModel::Channel));
        ASSERT_TRUE(report) << k.name << ": " << report.error().message;
        EXPECT_EQ(report->chart.orientation(), k.orientation) << k.name;
        EXPECT_LT((report->chart.corners[0] - spec.corners[0]).norm(), 0.5 * chartUnit(spec)) << k.name;
        EXPECT_LE(report->fit.correction.deltaEAfter, 1.0) << k.name;
        EXPECT_GT(report->chart.orientationMargin, 3.0) << k.name;
    }
}

TEST(ColorChart, CornersGivenByHandInAnyOrderMeasureTheSamePatches) {
    test::TempDir dir;
    const auto spec = greenCast();
    const auto photo = writeScene(dir, "manual", spec);
    auto detected = pipeline::calibrateFromChart(photo, request(ColorModel::Channel));
    ASSERT_TRUE(detected) << detected.error().message;
    const auto area = patchAreaCorners(spec);
    // Starting at the black corner and going the other way round.
    auto r = request(ColorModel::Channel);
    r.corners = std::array<Vector2d, 4>{area[2], area[1], area[0], area[3]};
    auto manual = pipeline::calibrateFromChart(photo, r);
    ASSERT_TRUE(manual) << manual.error().message;
    EXPECT_EQ(manual->chart.method, "corners");
    EXPECT_EQ(manual->chart.orientation(), "upright");
    for (int i = 0; i < 24; ++i)
        EXPECT_LT((manual->chart.patches[i].linear - detected->chart.patches[i].linear).norm(), 2e-3) << "patch " << i + 1;
    EXPECT_LE(manual->fit.correction.deltaEAfter, 1.0);
}

TEST(ColorChart, ClippedPatchesAreLeftOutAndNamed) {
    test::TempDir dir;
    auto spec = greenCast();
    spec.cast = Eigen::DiagonalMatrix<double, 3>(1.4, 1.1, 0.9);  // white and neutral 8 clip in red
    auto report = pipeline::calibrateFromChart(writeScene(dir, "bright", spec), request(ColorModel::Channel));
    ASSERT_TRUE(report) << report.error().message;
    EXPECT_FALSE(report->chart.patches[18].usable);
    EXPECT_EQ(report->chart.patches[18].problem, "clipped (bright)");
    EXPECT_FALSE(report->fit.patches[18].used);
    EXPECT_TRUE(report->chart.patches[23].usable);
    EXPECT_LT(report->chart.usableCount(), 24);
    EXPECT_LE(report->fit.correction.deltaEAfter, 1.0);

    spec.cast = Eigen::DiagonalMatrix<double, 3>(6.0, 6.0, 6.0);  // most of the chart burnt out
    auto burnt = pipeline::calibrateFromChart(writeScene(dir, "burnt", spec), request(ColorModel::Channel));
    ASSERT_FALSE(burnt);
    EXPECT_NE(burnt.error().message.find("clipped (bright)"), std::string::npos) << burnt.error().message;
    EXPECT_NE(burnt.error().message.find("of 24 patches can be measured"), std::string::npos) << burnt.error().message;
}

TEST(ColorChart, NoChartOrAPartialChartIsAClearError) {
    test::TempDir dir;
    const auto empty = dir.path() / "empty.png";
    ASSERT_TRUE(io::writeSrgbPng(empty, cv::Mat(900, 1200, CV_32FC3, cv::Scalar(0.2, 0.25, 0.3))));
    auto none = pipeline::calibrateFromChart(empty, request(ColorModel::Channel));
    ASSERT_FALSE(none);
    EXPECT_NE(none.error().message.find("no ColorChecker Classic found"), std::string::npos) << none.error().message;
    EXPECT_NE(none.error().message.find("corners"), std::string::npos);
    EXPECT_EQ(none.error().code, ErrorCode::ChartNotFound);  // the CLI adds "--corners" for this code

    // Half the chart beyond the right edge of the frame.
    auto spec = greenCast();
    for (auto& c : spec.corners) c.x() += 800;
    const auto partial = writeScene(dir, "partial", spec);
    auto cut = pipeline::calibrateFromChart(partial, request(ColorModel::Channel));
    ASSERT_FALSE(cut);
    const std::string& m = cut.error().message;
    EXPECT_TRUE(m.find("no ColorChecker Classic found") != std::string::npos ||
                m.find("outside the photo") != std::string::npos) << m;

    // By hand, with corners beyond the frame.
    auto r = request(ColorModel::Channel);
    r.corners = patchAreaCorners(spec);
    auto byHand = pipeline::calibrateFromChart(partial, r);
    ASSERT_FALSE(byHand);
    EXPECT_NE(byHand.error().message.find("outside the photo"), std::string::npos) << byHand.error().message;
}

TEST(ColorChart, CornersThatDoNotGoAroundTheChartAreRefused) {
    test::TempDir dir;
    const auto spec = greenCast();
    const auto photo = writeScene(dir, "crossed", spec);
    const auto area = patchAreaCorners(spec);
    auto r = request(ColorModel::Channel);
    r.corners = std::array<Vector2d, 4>{area[0], area[2], area[1], area[3]};
    auto crossed = pipeline::calibrateFromChart(photo, r);
    ASSERT_FALSE(crossed);
    EXPECT_NE(crossed.error().message.find("clockwise or counter-clockwise"), std::string::npos) << crossed.error().message;
}

TEST(ColorChart, CorrectionAppliesToImagesAndFlagsWhatLeavesTheRange) {
    model::ColorCorrection c;
    c.matrix = Eigen::DiagonalMatrix<float, 3>(2.0f, 1.0f, 0.5f);
    c.offset = Eigen::Vector3f(0.0f, 0.1f, 0.0f);
    cv::Mat image(1, 2, CV_32FC3);
    image.at<cv::Vec3f>(0, 0) = cv::Vec3f(0.2f, 0.3f, 0.4f);
    image.at<cv::Vec3f>(0, 1) = cv::Vec3f(0.6f, 0.3f, 0.4f);  // red leaves the range
    cv::Mat flags;
    pipeline::applyColorCorrection(image, c, &flags);
    EXPECT_NEAR(image.at<cv::Vec3f>(0, 0)[0], 0.4f, 1e-6);
    EXPECT_NEAR(image.at<cv::Vec3f>(0, 0)[1], 0.4f, 1e-6);
    EXPECT_NEAR(image.at<cv::Vec3f>(0, 0)[2], 0.2f, 1e-6);
    EXPECT_EQ(flags.at<std::uint8_t>(0, 0), 0);
    EXPECT_EQ(flags.at<std::uint8_t>(0, 1), 255);
    EXPECT_EQ(image.at<cv::Vec3f>(0, 1)[0], 1.0f);
}

}  // namespace
}  // namespace relume
