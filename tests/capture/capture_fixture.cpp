#include "capture/capture_fixture.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <tiffio.h>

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

void writeLinearDng(const fs::path& file, const cv::Mat& linearRgb) {
    TIFF* t = TIFFOpen(file.c_str(), "w");
    ASSERT_NE(t, nullptr) << file;
    const std::uint8_t version[4] = {1, 4, 0, 0};
    constexpr std::uint16_t kLinearRaw = 34892;
    TIFFSetField(t, TIFFTAG_SUBFILETYPE, 0);
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, linearRgb.cols);
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, linearRgb.rows);
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, 16);
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, 3);
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, kLinearRaw);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(t, TIFFTAG_COMPRESSION, COMPRESSION_NONE);
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, linearRgb.rows);
    TIFFSetField(t, TIFFTAG_MAKE, "Relume");
    TIFFSetField(t, TIFFTAG_MODEL, "Synthetic");
    TIFFSetField(t, TIFFTAG_DNGVERSION, version);
    TIFFSetField(t, TIFFTAG_DNGBACKWARDVERSION, version);
    TIFFSetField(t, TIFFTAG_UNIQUECAMERAMODEL, "Relume Synthetic");
    // XYZ (D65) to linear sRGB: the "camera" sees in sRGB primaries, so LibRaw's sRGB output is it.
    const float xyzToSrgb[9] = {3.2406f, -1.5372f, -0.4986f, -0.9689f, 1.8758f, 0.0415f, 0.0557f, -0.2040f, 1.0570f};
    TIFFSetField(t, TIFFTAG_COLORMATRIX1, 9, xyzToSrgb);
    const float neutral[3] = {1, 1, 1};
    TIFFSetField(t, TIFFTAG_ASSHOTNEUTRAL, 3, neutral);
    TIFFSetField(t, TIFFTAG_CALIBRATIONILLUMINANT1, 21);  // D65
    std::vector<std::uint16_t> row(static_cast<std::size_t>(linearRgb.cols) * 3);
    for (int y = 0; y < linearRgb.rows; ++y) {
        const auto* in = linearRgb.ptr<cv::Vec3f>(y);
        for (int x = 0; x < linearRgb.cols; ++x)
            for (int c = 0; c < 3; ++c)
                row[3 * x + c] = static_cast<std::uint16_t>(std::lround(std::clamp(in[x][c], 0.0f, 1.0f) * 65535.0f));
        TIFFWriteScanline(t, row.data(), static_cast<std::uint32_t>(y), 0);
    }
    TIFFClose(t);
}

}  // namespace relume::test
