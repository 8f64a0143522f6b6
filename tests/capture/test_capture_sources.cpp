// The other sources of shots and formats: the watch folder (files written by other software),
// and camera RAW through LibRaw on a real camera's file.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <set>
#include <thread>

#include "capture/capture_fixture.h"
#include "capture/watch_folder.h"
#include "io/image_io.h"
#include "support/fault_camera.h"

namespace relume {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

void writeBytes(const fs::path& p, const std::vector<unsigned char>& bytes, std::size_t from, std::size_t to,
                bool append) {
    std::ofstream out(p, std::ios::binary | (append ? std::ios::app : std::ios::trunc));
    out.write(reinterpret_cast<const char*>(bytes.data() + from), static_cast<std::streamsize>(to - from));
}

std::vector<fs::path> pollFor(capture::WatchFolder& w, std::chrono::milliseconds time) {
    std::vector<fs::path> all;
    const auto end = std::chrono::steady_clock::now() + time;
    while (std::chrono::steady_clock::now() < end) {
        auto got = w.poll();
        EXPECT_TRUE(got) << (got ? "" : got.error().message);
        if (!got) break;
        all.insert(all.end(), got->begin(), got->end());
        std::this_thread::sleep_for(50ms);
    }
    return all;
}

TEST(WatchFolder, TakesAFileOnlyOnceCompleteEachOnceOldestFirst) {
    test::TempDir dir("relume-watch");
    const fs::path in = dir / "in";
    fs::create_directories(in);
    const auto& scene = test::captureScene();
    const auto a = test::fileBytes(scene.jpegs[0].string());
    const auto b = test::fileBytes(scene.jpegs[1].string());
    capture::WatchFolder watch(in, {}, 200ms);

    // Half a file, a pause longer than the stability wait: still not taken (not readable to its end).
    writeBytes(in / "B.JPG", b, 0, b.size() / 2, false);
    EXPECT_TRUE(pollFor(watch, 500ms).empty()) << "a file cut short is not taken";
    writeBytes(in / "A.JPG", a, 0, a.size(), false);
    std::this_thread::sleep_for(20ms);
    writeBytes(in / "B.JPG", b, b.size() / 2, b.size(), true);  // B finished after A: A is older
    const auto taken = pollFor(watch, 800ms);
    ASSERT_EQ(taken.size(), 2u);
    EXPECT_EQ(taken[0].filename(), "A.JPG");
    EXPECT_EQ(taken[1].filename(), "B.JPG");
    EXPECT_TRUE(pollFor(watch, 400ms).empty()) << "each file once";

    // Names the project already holds are not taken again after a restart.
    capture::WatchFolder again(in, {"A.JPG"}, 100ms);
    const auto second = pollFor(again, 400ms);
    ASSERT_EQ(second.size(), 1u);
    EXPECT_EQ(second[0].filename(), "B.JPG");
}

TEST(WatchFolder, AFolderThatDisappearsIsAClearError) {
    test::TempDir dir("relume-watch");
    fs::create_directories(dir / "card");
    capture::WatchFolder watch(dir / "card");
    ASSERT_TRUE(watch.poll());
    fs::remove_all(dir / "card");
    auto gone = watch.poll();
    ASSERT_FALSE(gone);
    EXPECT_EQ(gone.error().code, ErrorCode::NotFound);
    EXPECT_NE(gone.error().message.find("watch folder is gone"), std::string::npos) << gone.error().message;
}

TEST(Raw, ARealCameraRawDecodesToLinearSixteenBit) {
    // A Canon EOS 30D CR2 (tests/data/raw/README.md).
    const fs::path raw = fs::path(RELUME_TEST_SOURCE_DIR) / "data/raw/IMG_5952.CR2";
    auto image = io::loadLinearImage(raw);
    ASSERT_TRUE(image) << image.error().message;
    EXPECT_EQ(image->sourceBits, 16);
    EXPECT_EQ(image->rgb.cols, 3522);
    EXPECT_EQ(image->rgb.rows, 2348);
    // Linear 16-bit data: many more levels than 8 bits hold, a dark linear mean (no tone curve).
    std::set<float> levels;
    double sum = 0;
    for (int y = 0; y < image->rgb.rows; y += 7)
        for (int x = 0; x < image->rgb.cols; x += 7) {
            const float g = image->rgb.at<cv::Vec3f>(y, x)[1];
            ASSERT_TRUE(std::isfinite(g));
            levels.insert(g);
            sum += g;
        }
    const double mean = sum / ((image->rgb.rows / 7 + 1) * (image->rgb.cols / 7 + 1));
    EXPECT_GT(levels.size(), 2000u);
    EXPECT_GT(mean, 0.005);
    EXPECT_LT(mean, 0.5);
    EXPECT_TRUE(capture::readableToEnd(raw));
}

}  // namespace
}  // namespace relume
