// `relume color` end to end: a synthetic acquisition and a chart photo of its camera rendered
// under a known cast; the correction is stored, applied to the samples at the next fit, removed
// again; a chart photo alone; the bad inputs of the issue each leave the project as it was.
#include <gtest/gtest.h>

#include <iostream>
#include <nlohmann/json.hpp>

#include "io/image_io.h"
#include "pipeline/session.h"
#include "cli_run.h"
#include "support/test_support.h"
#include "synth/color_chart_scene.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::runRelume;

using test::relumeJson;

constexpr int kWidth = 640, kHeight = 480;

// A chart photo of the view's camera: red at half strength (a cast the correction must undo).
fs::path writeChart(const fs::path& folder, const std::string& name, double shiftX = 0, double exposure = 1.0,
                    int width = kWidth, int height = kHeight) {
    synth::ChartSceneSpec spec;
    spec.width = width;
    spec.height = height;
    spec.corners = {Eigen::Vector2d(120 + shiftX, 110), Eigen::Vector2d(520 + shiftX, 120),
                    Eigen::Vector2d(515 + shiftX, 385), Eigen::Vector2d(125 + shiftX, 375)};
    spec.cast = Eigen::DiagonalMatrix<double, 3>(0.5, 1.0, 1.0);
    spec.exposure = exposure;
    const fs::path file = folder / (name + ".png");
    EXPECT_TRUE(io::writeSrgbPng(file, synth::renderChartScene(*calib::chartReference("xrite"), spec)));
    return file;
}

struct ColorProject {
    test::TempDir dir{"relume-cli-color"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 3, kWidth, kHeight, 6, 2, false);
    fs::path project = dir / "sphere.relume";
    fs::path chart = writeChart(dir.path(), "chart");

    ColorProject() {
        EXPECT_EQ(runRelume({"new", project.string(), "--mesh", files.mesh.string()}).exitCode, 0);
        EXPECT_EQ(runRelume({"add-view", project.string(), "--camera", files.camera.string(), "--name", "front"}).exitCode, 0);
        std::vector<std::string> args = {"add-photo", project.string(), "--view", "front", "--lp", files.lights.string()};
        for (const auto& f : files.fitPhotoArgs()) args.push_back(f);
        EXPECT_EQ(runRelume(args).exitCode, 0);
        std::vector<std::string> control = {"add-photo", project.string(), "--view", "front", "--control", "--lp",
                                            files.lights.string()};
        for (const auto& f : files.controlPhotos) control.push_back(f.string());
        EXPECT_EQ(runRelume(control).exitCode, 0);
    }
    std::string p() const { return project.string(); }
};

// Every stored sample of the project (what the fit sees), by photo.
std::vector<samples::PhotoSamples> storedSamples(const fs::path& project) {
    auto s = pipeline::Session::open(project);
    EXPECT_TRUE(s);
    EXPECT_TRUE(s->updateSamples());
    return s->store().photos();
}

void expectRefusedAndUnchanged(const ColorProject& c, const std::vector<std::string>& args, const std::string& text) {
    const auto before = test::snapshot(c.project);
    const auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, 1) << r.out << r.err;
    EXPECT_EQ(r.err.rfind("relume: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(c.project), before) << "the project changed after: " << r.err;
}

}  // namespace

TEST(CliColor, CalibratesAViewAppliesItAtTheNextFitAndTurnsItOff) {
    ColorProject c;
    auto first = relumeJson({"fit", c.p(), "--json"});
    EXPECT_EQ(first["photos_projected"], 6);
    const auto before = storedSamples(c.project);

    const fs::path image = c.dir / "before_after.png";
    auto j = relumeJson({"color", c.p(), "--view", "front", "--chart", c.chart.string(), "--image", image.string(), "--json"});
    EXPECT_EQ(j["view"], "front");
    EXPECT_EQ(j["model"], "channel");
    EXPECT_EQ(j["detection"], "mcc");
    EXPECT_EQ(j["orientation"], "upright");
    EXPECT_FALSE(j["mask_chart"].get<bool>());  // a separate chart photo: the chart is not in the scene
    EXPECT_GT(j["delta_e_before"].get<double>(), 5.0);
    EXPECT_LE(j["delta_e_after"].get<double>(), 1.0);
    ASSERT_EQ(j["patches"].size(), 24u);
    const auto& white = j["patches"][18];
    EXPECT_EQ(white["patch"], 19);
    EXPECT_EQ(white["name"], "white 9.5 (.05 D)");
    for (const char* key : {"measured_linear", "reference_linear", "corrected_linear"}) EXPECT_EQ(white[key].size(), 3u);
    EXPECT_LT(white["delta_e_after"].get<double>(), white["delta_e_before"].get<double>());
    EXPECT_NEAR(j["matrix"][0][0].get<double>(), 2.0, 0.1);  // red was at half strength
    EXPECT_TRUE(fs::exists(image));
    EXPECT_TRUE(fs::exists(c.project / j["chart_file"].get<std::string>())) << "the chart photo is kept in the project";

    auto info = relumeJson({"info", c.p(), "--json"});
    ASSERT_FALSE(info["views"][0]["color"].is_null());
    EXPECT_EQ(info["views"][0]["color"]["model"], "channel");
    const auto text = runRelume({"info", c.p()});
    EXPECT_NE(text.out.find("colour: channel correction from charts/"), std::string::npos) << text.out;

    // The view's photos are re-projected with the correction: each kept sample is the corrected
    // raw sample, also where the gain of 2 lifts it above 1 (the samples keep that headroom), and
    // no sample is lost to the correction.
    auto refit = relumeJson({"fit", c.p(), "--json"});
    EXPECT_EQ(refit["photos_projected"], 6);
    for (const auto& counts : refit["sample_counts"]) EXPECT_EQ(counts["beyond_range"], 0) << counts;
    const auto after = storedSamples(c.project);
    ASSERT_EQ(after.size(), before.size());
    std::size_t compared = 0, aboveOne = 0;
    for (std::size_t k = 0; k < before.size(); ++k) {
        EXPECT_GE(after[k].rangeExponent(), 1) << "a red gain of 2 needs a range above 1";
        for (std::uint32_t v = 0; v < before[k].vertexCount(); ++v) {
            if (!before[k].has(v)) continue;
            ASSERT_TRUE(after[k].has(v)) << "photo " << k << ", vertex " << v << ": lost to the correction";
            const auto& raw = before[k].rgb()[before[k].indexOf(v)];
            const auto& corrected = after[k].rgb()[after[k].indexOf(v)];
            for (int ch = 0; ch < 3; ++ch) {
                const double expected = j["matrix"][ch][ch].get<double>() * raw[ch] / 65535.0 + j["offset"][ch].get<double>();
                const double stored = corrected[ch] * after[k].rangeScale() / 65535.0;
                EXPECT_NEAR(stored, std::max(expected, 0.0), 2e-4) << "vertex " << v;
                aboveOne += expected >= 1.0;
            }
            ++compared;
        }
    }
    EXPECT_GT(compared, 500u);
    EXPECT_GT(aboveOne, 0u) << "the case needs corrected values above 1";

    auto off = relumeJson({"color", c.p(), "--view", "front", "--off", "--json"});
    EXPECT_TRUE(off["removed"].get<bool>());
    EXPECT_TRUE(relumeJson({"info", c.p(), "--json"})["views"][0]["color"].is_null());
    const auto again = storedSamples(c.project);
    for (std::size_t k = 0; k < before.size(); ++k) EXPECT_EQ(again[k].rgb(), before[k].rgb()) << "photo " << k;

    // Undo brings the correction back, byte for byte; undo again takes it away with its chart copy.
    const auto manifestNow = [&] { return test::readText(fs::path(c.p()) / "project.json"); };
    const std::string withoutColour = manifestNow();
    ASSERT_EQ(runRelume({"undo", c.p()}).exitCode, 0);  // the clearing
    EXPECT_FALSE(relumeJson({"info", c.p(), "--json"})["views"][0]["color"].is_null());
    const std::string chartFile = relumeJson({"info", c.p(), "--json"})["views"][0]["color"]["chart_file"];
    ASSERT_TRUE(fs::exists(fs::path(c.p()) / chartFile));
    ASSERT_EQ(runRelume({"undo", c.p()}).exitCode, 0);  // the calibration
    EXPECT_TRUE(relumeJson({"info", c.p(), "--json"})["views"][0]["color"].is_null());
    EXPECT_FALSE(fs::exists(fs::path(c.p()) / chartFile)) << "the chart copy goes to the trash";
    ASSERT_EQ(runRelume({"redo", c.p()}).exitCode, 0);
    EXPECT_TRUE(fs::exists(fs::path(c.p()) / chartFile));
    EXPECT_NE(manifestNow(), withoutColour);
}

// A chart photo taken darker than the object's photos: gains of 2.5 (5 for red, with the cast).
// Every sample the raw photos give is kept, corrected (saturation is judged on the raw pixels),
// so the fit has what it had without the correction and the model the corrected brightness.
TEST(CliColor, LargeGainsKeepEverySampleAndTheCorrectedBrightness) {
    ColorProject c;
    const auto raw = relumeJson({"fit", c.p(), "--json"});
    const fs::path dark = writeChart(c.dir.path(), "dark", 0, 0.4);
    const auto j = relumeJson({"color", c.p(), "--view", "front", "--chart", dark.string(), "--json"});
    EXPECT_GT(j["matrix"][1][1].get<double>(), 2.2);
    EXPECT_GT(j["matrix"][0][0].get<double>(), 4.4);
    const auto corrected = relumeJson({"fit", c.p(), "--json"});
    std::cout << "large gains: samples " << raw["samples"] << " raw, " << corrected["samples"] << " corrected; "
              << "under-determined vertices " << raw["under_determined"] << " raw, " << corrected["under_determined"]
              << " corrected\n";
    // The model renders at the corrected brightness: the corrected control photos agree with it.
    const auto v = relumeJson({"validate", c.p(), "--json"});
    std::cout << "large gains: control PSNR " << v["mean_psnr_srgb"].get<double>() << " dB sRGB\n";
    EXPECT_GT(v["mean_psnr_srgb"].get<double>(), 30.0);
    EXPECT_EQ(corrected["samples"], raw["samples"]);
    EXPECT_EQ(corrected["fitted"], raw["fitted"]);
    EXPECT_EQ(corrected["under_determined"], raw["under_determined"]);
    ASSERT_EQ(corrected["sample_counts"].size(), 6u);
    for (std::size_t k = 0; k < 6; ++k) {
        const auto& before = raw["sample_counts"][k];
        const auto& after = corrected["sample_counts"][k];
        EXPECT_EQ(after["beyond_range"], 0) << after;
        EXPECT_EQ(after["saturated"], before["saturated"]) << "clipping is judged on the raw pixels";
        EXPECT_EQ(after["kept"], before["kept"]);
    }

    // A chart far darker still (red gain 25): what the correction takes beyond the 16× the samples
    // can hold is dropped, counted per photo, and named by `fit`.
    const fs::path darker = writeChart(c.dir.path(), "darker", 0, 0.08);
    ASSERT_EQ(runRelume({"color", c.p(), "--view", "front", "--chart", darker.string()}).exitCode, 0);
    const auto beyond = relumeJson({"fit", c.p(), "--json"});
    const auto text = runRelume({"fit", c.p()});
    std::size_t named = 0;
    for (const auto& counts : beyond["sample_counts"]) {
        const std::size_t dropped = counts["saturated"].get<std::size_t>() + counts["beyond_range"].get<std::size_t>();
        if (dropped < 10 || 100 * dropped <= counts["lit"].get<std::size_t>()) continue;
        ++named;
        const std::string line = "photo " + std::to_string(counts["photo"].get<int>()) + ": " + std::to_string(dropped) +
                                 " of its " + std::to_string(counts["lit"].get<std::size_t>()) + " lit samples dropped";
        EXPECT_NE(text.out.find(line), std::string::npos) << line << "\n" << text.out;
    }
    EXPECT_GT(named, 0u) << text.out;
}

TEST(CliColor, ChartOnlyMeasuresAPhotoWithoutAProject) {
    test::TempDir dir;
    const fs::path chart = writeChart(dir.path(), "alone");
    auto j = relumeJson({"color", "--chart-only", chart.string(), "--model", "matrix", "--json"});
    EXPECT_EQ(j["model"], "matrix");
    EXPECT_LE(j["delta_e_after"].get<double>(), 1.0);
    EXPECT_GT(j["delta_e_before"].get<double>(), j["delta_e_after"].get<double>());
    EXPECT_EQ(j["patches"].size(), 24u);
    const auto text = runRelume({"color", "--chart-only", chart.string()});
    EXPECT_EQ(text.exitCode, 0) << text.err;
    EXPECT_NE(text.out.find("channel correction (linear fit, reference xrite): mean ΔE00"), std::string::npos) << text.out;
    EXPECT_NE(text.out.find("19  white 9.5 (.05 D)"), std::string::npos) << text.out;
}

TEST(CliColor, BadInputIsRefusedAndTheViewKeepsItsCorrection) {
    ColorProject c;
    auto good = relumeJson({"color", c.p(), "--view", "front", "--chart", c.chart.string(), "--json"});
    ASSERT_FALSE(good.is_null());

    // A photo without a chart: one of the view's own photos.
    expectRefusedAndUnchanged(c, {"color", c.p(), "--view", "front", "--chart", "1"}, "no ColorChecker Classic found");
    // Half the chart beyond the frame.
    const fs::path partial = writeChart(c.dir.path(), "partial", 330);
    const auto r = runRelume({"color", c.p(), "--view", "front", "--chart", partial.string()});
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_TRUE(r.err.find("no ColorChecker Classic found") != std::string::npos ||
                r.err.find("outside the photo") != std::string::npos) << r.err;
    expectRefusedAndUnchanged(c, {"color", c.p(), "--view", "front", "--chart", partial.string()}, "keeps its previous colours");
    // Burnt out: most patches clipped.
    const fs::path burnt = writeChart(c.dir.path(), "burnt", 0, 5.0);
    expectRefusedAndUnchanged(c, {"color", c.p(), "--view", "front", "--chart", burnt.string()}, "clipped (bright)");
    // A chart photo of another camera (size), and a photo of another view.
    const fs::path other = writeChart(c.dir.path(), "other", 0, 1.0, 800, 600);
    expectRefusedAndUnchanged(c, {"color", c.p(), "--view", "front", "--chart", other.string()}, "a photo of another view?");
    ASSERT_EQ(runRelume({"add-view", c.p(), "--camera", c.files.camera.string(), "--name", "side"}).exitCode, 0);
    ASSERT_EQ(runRelume({"add-photo", c.p(), "--view", "side", "--light", "0,0,1", c.chart.string()}).exitCode, 0);
    const int sidePhoto = relumeJson({"info", c.p(), "--json"})["photos"].back()["id"].get<int>();
    expectRefusedAndUnchanged(c, {"color", c.p(), "--view", "front", "--chart", std::to_string(sidePhoto)},
                              "belongs to view \"side\"");
    // Corners that are not four points, a reference file that is not one, an unknown model.
    expectRefusedAndUnchanged(c, {"color", c.p(), "--view", "front", "--chart", c.chart.string(), "--corners", "1,2,3"},
                              "--corners: 3 numbers");
    test::writeText(c.dir / "ref.csv", "50,0,0\n");
    expectRefusedAndUnchanged(c, {"color", c.p(), "--view", "front", "--chart", c.chart.string(), "--reference",
                                  (c.dir / "ref.csv").string()}, "1 patches");
    const auto unknown = runRelume({"color", c.p(), "--view", "front", "--chart", c.chart.string(), "--model", "lut"});
    EXPECT_NE(unknown.exitCode, 0);
    // Through all of it the first correction stayed.
    auto info = relumeJson({"info", c.p(), "--json"});
    ASSERT_FALSE(info["views"][0]["color"].is_null());
    EXPECT_DOUBLE_EQ(info["views"][0]["color"]["delta_e_after"].get<double>(), good["delta_e_after"].get<double>());

    // The chart as one of the view's photos: taken in place, masked out of the projections.
    ASSERT_EQ(runRelume({"add-photo", c.p(), "--view", "front", "--control", "--light", "0,0,1", c.chart.string()}).exitCode, 0);
    auto inPlace = relumeJson({"color", c.p(), "--view", "front", "--chart", "chart.png", "--json"});
    EXPECT_TRUE(inPlace["mask_chart"].get<bool>());
    EXPECT_GT(inPlace["chart_photo"].get<int>(), 0);
    auto session = pipeline::Session::open(c.project);
    ASSERT_TRUE(session);
    const cv::Mat mask = session->projectionOptions(0).mask;
    ASSERT_FALSE(mask.empty());
    EXPECT_EQ(mask.at<std::uint8_t>(250, 320), 255) << "the chart's middle is masked";
    EXPECT_EQ(mask.at<std::uint8_t>(20, 20), 0) << "the rest of the frame is not";
}
