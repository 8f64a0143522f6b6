#include "capture/capture_fixture.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "io/lp_file.h"
#include "pipeline/view_setup.h"
#include "support/fault_camera.h"

namespace relume::test {
namespace fs = std::filesystem;

namespace {

struct SceneHolder {
    TempDir dir{"relume-capture-scene"};
    CaptureScene scene;
    SceneHolder() {
        SphereAcquisition a = writeSphereAcquisition(dir.path(), 4, 320, 240, 8, 0, true);
        scene.mesh = a.mesh;
        scene.camera = a.camera;
        auto lp = io::readLp(a.lights);
        for (const auto& png : a.fitPhotos) {
            const cv::Mat image = cv::imread(png.string(), cv::IMREAD_UNCHANGED);
            const fs::path jpeg = dir / ("DSC_" + png.stem().string() + ".JPG");
            cv::imwrite(jpeg.string(), image, {cv::IMWRITE_JPEG_QUALITY, 95});
            scene.jpegs.push_back(jpeg);
            scene.truth.push_back(lp ? lp->find(png.filename().string())->light : Eigen::Vector3d::UnitZ());
        }
    }
};

}  // namespace

const CaptureScene& captureScene() {
    static SceneHolder holder;
    return holder.scene;
}

pipeline::Session makeCaptureProject(const fs::path& folder) {
    const CaptureScene& scene = captureScene();
    auto s = pipeline::Session::create(folder, scene.mesh);
    EXPECT_TRUE(s) << (s ? "" : s.error().message);
    pipeline::NewView v;
    v.camera = scene.camera;
    v.name = "front";
    auto added = pipeline::addView(*s, v);
    EXPECT_TRUE(added) << (added ? "" : added.error().message);
    return std::move(*s);
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

std::vector<unsigned char> paddedJpeg(const fs::path& jpeg, std::size_t size) {
    std::vector<unsigned char> in = fileBytes(jpeg.string());
    // SOI, then COM (FF FE) with a 2-byte length that counts itself: the padding sits inside it.
    const std::size_t extra = size - in.size();
    EXPECT_GE(size, in.size() + 4);
    EXPECT_LE(extra, 65535u);
    std::vector<unsigned char> out(in.begin(), in.begin() + 2);
    out.push_back(0xFF);
    out.push_back(0xFE);
    const std::size_t length = extra - 2;
    out.push_back(static_cast<unsigned char>(length >> 8));
    out.push_back(static_cast<unsigned char>(length & 0xFF));
    out.insert(out.end(), length - 2, ' ');
    out.insert(out.end(), in.begin() + 2, in.end());
    EXPECT_EQ(out.size(), size);
    return out;
}

}  // namespace relume::test
