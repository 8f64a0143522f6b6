// The figures on real chart photos (shared data, README there): three industrial-camera
// photos of a ColorChecker Classic under D65, TL84 and CWF light, strongly green and not white
// balanced, and a phone photo of a chart in a cluttered scene.
#include <gtest/gtest.h>

#include <cstdio>

#include "pipeline/color_calibration.h"
#include <opencv2/imgcodecs.hpp>

#include "support/test_support.h"

namespace relume {
namespace {

using model::ColorFitSpace;
using model::ColorModel;

pipeline::ColorRequest request(ColorModel model, model::ToneCurve curve = model::ToneCurve::None) {
    pipeline::ColorRequest r;
    r.model = model;
    r.curve = curve;
    return r;
}

TEST(ColorReal, MindvisionChartsUnderThreeLights) {
    const char* lights[] = {"d65", "TL84", "CWF"};
    double channelSum = 0, matrixSum = 0, gammaSum = 0;
    std::printf("light  detection  orientation  usable  ΔE00 before  channel  matrix  matrix+gamma\n");
    for (const char* light : lights) {
        const auto photo = test::dataPath(std::string("colorchecker/mindvision_luimoli/mindvision/") + light + "_colorchecker.jpg");
        auto channel = pipeline::calibrateFromChart(photo, request(ColorModel::Channel));
        ASSERT_TRUE(channel) << light << ": " << channel.error().message;
        auto matrix = pipeline::calibrateFromChart(photo, request(ColorModel::Matrix));
        ASSERT_TRUE(matrix) << light << ": " << matrix.error().message;
        auto gamma = pipeline::calibrateFromChart(photo, request(ColorModel::Matrix, model::ToneCurve::Gamma));
        ASSERT_TRUE(gamma) << light << ": " << gamma.error().message;
        const auto& c = channel->fit.correction;
        std::printf("%-5s  %-9s  %-11s  %6d  %11.2f  %7.2f  %6.2f  %12.2f\n", light, channel->chart.method.c_str(),
                    channel->chart.orientation().c_str(), channel->chart.usableCount(), c.deltaEBefore, c.deltaEAfter,
                    matrix->fit.correction.deltaEAfter, gamma->fit.correction.deltaEAfter);
        // These photos are not sRGB-encoded (the grays follow a power of about 0.6): the fit says so.
        ASSERT_FALSE(channel->fit.notes.empty()) << light;
        EXPECT_NE(channel->fit.notes[0].find("gamma"), std::string::npos);
        gammaSum += gamma->fit.correction.deltaEAfter;
        EXPECT_EQ(channel->chart.method, "mcc") << light;
        EXPECT_EQ(channel->chart.orientation(), "upright") << light;
        EXPECT_GE(channel->chart.usableCount(), 22) << light;
        EXPECT_LE(c.deltaEAfter, 0.5 * c.deltaEBefore) << light;
        channelSum += c.deltaEAfter;
        matrixSum += matrix->fit.correction.deltaEAfter;
    }
    std::printf("mean over the three: channel %.2f, matrix %.2f, matrix+gamma %.2f\n", channelSum / 3, matrixSum / 3,
                gammaSum / 3);
    EXPECT_LT(matrixSum, channelSum);
    EXPECT_LT(gammaSum / 3, 5.0);
}

TEST(ColorReal, PhonePhotoInAClutteredSceneIsDetected) {
    test::TempDir dir;
    auto r = request(ColorModel::Channel);
    r.comparisonImage = dir.path() / "phone_before_after.png";
    auto report = pipeline::calibrateFromChart(test::dataPath("colorchecker/phone_pedrodiamel.jpg"), r);
    ASSERT_TRUE(report) << report.error().message;
    std::printf("phone: %s, %s, %d usable, ΔE00 %.2f → %.2f\n", report->chart.method.c_str(),
                report->chart.orientation().c_str(), report->chart.usableCount(), report->fit.correction.deltaEBefore,
                report->fit.correction.deltaEAfter);
    EXPECT_EQ(report->chart.orientation(), "upright");
    EXPECT_GE(report->chart.usableCount(), 20);
    EXPECT_LT(report->fit.correction.deltaEAfter, report->fit.correction.deltaEBefore);
    // The chart box encloses the chart seen in the photo (about x 230–540, y 270–485).
    EXPECT_NEAR(report->chart.corners[0].x(), 235, 15);
    EXPECT_NEAR(report->chart.corners[2].y(), 463, 15);
    const cv::Mat image = cv::imread(r.comparisonImage->string());
    ASSERT_FALSE(image.empty());
    EXPECT_GT(image.cols, image.rows);
}

}  // namespace
}  // namespace relume
