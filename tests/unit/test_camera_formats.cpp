// Camera files of other tools: the hand-written examples of tests/data/cameras encode the sceaux
// cameras of photos 00000.jpg and 00001.jpg; imported, they must project the sceaux mesh to the
// same pixels as the reference (OpenMVS) cameras. Round trips, bad input and the EXIF focal.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>

#include "io/camera_formats.h"
#include "io/exif_focal.h"
#include "io/mesh_io.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;

namespace {

const fs::path kFiles = RELUME_CAMERA_FILES;

// The reference camera, read by the project's own reader of the OpenMVS layout.
model::Camera sceauxCamera(int image) { return test::sceauxCamera(image); }

const std::vector<Eigen::Vector3d>& sceauxVertices() {
    static const std::vector<Eigen::Vector3d> vertices = [] {
        auto mesh = io::loadMesh(test::dataPath("sceaux/scene_mesh.ply"));
        EXPECT_TRUE(mesh) << mesh.error().message;
        std::vector<Eigen::Vector3d> v;
        if (mesh)
            for (const auto& p : mesh->mesh.positions) v.push_back(p.cast<double>());
        return v;
    }();
    return vertices;
}

// The largest distance in pixels between the two cameras' projections of the mesh vertices that
// fall in the image; infinite when a vertex is in front of one camera only.
double maxProjectionGap(const model::Camera& a, const model::Camera& b) {
    double gap = 0;
    std::size_t compared = 0;
    for (const auto& v : sceauxVertices()) {
        const auto pa = a.project(v), pb = b.project(v);
        if (pa.has_value() != pb.has_value()) return std::numeric_limits<double>::infinity();
        if (!pa || pa->x() < 0 || pa->y() < 0 || pa->x() > a.width || pa->y() > a.height) continue;
        gap = std::max(gap, (*pa - *pb).norm());
        ++compared;
    }
    EXPECT_GT(compared, 1000u) << "the mesh should fill much of the photo";
    return gap;
}

model::Camera picked(const std::vector<io::NamedCamera>& cameras, const std::string& image) {
    auto c = io::pickCamera(cameras, image);
    EXPECT_TRUE(c) << c.error().message;
    return c ? *c : model::Camera{};
}

void expectSceaux(const std::vector<io::NamedCamera>& cameras, const std::string& first, const std::string& second) {
    ASSERT_EQ(cameras.size(), 2u);
    EXPECT_EQ(cameras[0].image, first);
    EXPECT_EQ(cameras[1].image, second);
    for (int i = 0; i < 2; ++i) {
        const auto ref = sceauxCamera(i);
        const auto& c = cameras[i].camera;
        EXPECT_EQ(c.width, 2832);
        EXPECT_EQ(c.height, 2128);
        EXPECT_FALSE(c.hasDistortion());
        EXPECT_LT((c.center() - ref.center()).norm(), 1e-9);
        EXPECT_LT(maxProjectionGap(c, ref), 1e-3) << "image " << i;
    }
}

std::string importError(const fs::path& file, io::CameraFormat format) {
    auto r = io::importCameras(file, format);
    EXPECT_FALSE(r) << file << " should be refused";
    return r ? "" : r.error().message;
}

void expectContains(const std::string& message, const std::string& needle) {
    EXPECT_NE(message.find(needle), std::string::npos) << "'" << needle << "' not in: " << message;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
}

}  // namespace

TEST(CameraFormats, ParseNames) {
    EXPECT_EQ(io::parseCameraFormat("mlp"), io::CameraFormat::MeshLab);
    EXPECT_EQ(io::parseCameraFormat("colmap"), io::CameraFormat::Colmap);
    EXPECT_EQ(io::parseCameraFormat("metashape"), io::CameraFormat::Metashape);
    EXPECT_EQ(io::parseCameraFormat("json"), io::CameraFormat::Json);
    EXPECT_FALSE(io::parseCameraFormat("bundler"));
    EXPECT_STREQ(io::cameraFormatName(io::CameraFormat::MeshLab), "mlp");
}

// The tests below compare within 1e-3 px: a pixel-convention slip (0.5 px) must be caught.
TEST(CameraFormats, HalfPixelShiftIsCaught) {
    auto ref = sceauxCamera(0);
    auto shifted = ref;
    shifted.cx += 0.5;
    EXPECT_GT(maxProjectionGap(shifted, ref), 0.49);
    shifted = ref;
    shifted.cy -= 0.5;
    EXPECT_GT(maxProjectionGap(shifted, ref), 0.49);
}

TEST(CameraFormats, MeshLabProjectMatchesReference) {
    std::vector<std::string> notes;
    auto cams = io::importCameras(kFiles / "sceaux.mlp", io::CameraFormat::MeshLab, &notes);
    ASSERT_TRUE(cams) << cams.error().message;
    expectSceaux(*cams, "00000.jpg", "00001.jpg");
    EXPECT_TRUE(notes.empty());
    EXPECT_LT(maxProjectionGap(picked(*cams, "00001.jpg"), sceauxCamera(1)), 1e-3);
}

TEST(CameraFormats, ColmapTextModelMatchesReference) {
    for (const fs::path& given : {kFiles / "colmap", kFiles / "colmap" / "cameras.txt", kFiles / "colmap" / "images.txt"}) {
        auto cams = io::importCameras(given, io::CameraFormat::Colmap);
        ASSERT_TRUE(cams) << given << ": " << cams.error().message;
        expectSceaux(*cams, "00000.jpg", "00001.jpg");
    }
}

TEST(CameraFormats, MetashapeXmlMatchesReference) {
    auto cams = io::importCameras(kFiles / "sceaux_metashape.xml", io::CameraFormat::Metashape);
    ASSERT_TRUE(cams) << cams.error().message;
    expectSceaux(*cams, "00000", "00001");  // Metashape labels often drop the extension
    // Photos match by name without extension; the adjusted calibration wins over the initial one.
    EXPECT_LT(maxProjectionGap(picked(*cams, "00001.jpg"), sceauxCamera(1)), 1e-3);
}

TEST(CameraFormats, MetashapeDistortionAffinityAndChunkTransform) {
    std::vector<std::string> notes;
    auto cams = io::importCameras(kFiles / "metashape_distorted_chunk.xml", io::CameraFormat::Metashape, &notes);
    ASSERT_TRUE(cams) << cams.error().message;
    ASSERT_EQ(cams->size(), 2u);  // the camera without a transform is skipped, with a note
    ASSERT_EQ(notes.size(), 1u);
    expectContains(notes[0], "00002.jpg");
    expectContains(notes[0], "not aligned");
    for (int i = 0; i < 2; ++i) {
        const auto& c = (*cams)[i].camera;
        // Expected OpenCV values, by hand: fx = f + b1, fy = f; p1 = Metashape's P2, p2 = its P1.
        EXPECT_NEAR(c.fx, 2985.3283429154812, 1e-9);
        EXPECT_NEAR(c.fy, 2981.8283429154812, 1e-9);
        EXPECT_NEAR(c.cx, 1452.1358632578272, 1e-9);
        EXPECT_NEAR(c.cy, 1125.0339388744535, 1e-9);
        const std::array<double, 5> dist = {-0.05, 0.01, -0.0003, 0.0002, 0.001};
        for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(c.dist[k], dist[k]) << k;
        // The chunk transform (with its scale 2.5) brings the poses back to the sceaux world.
        auto ref = sceauxCamera(i);
        EXPECT_LT((c.center() - ref.center()).norm(), 1e-9);
        EXPECT_LT((c.R - ref.R).norm(), 1e-9);
        ref.fy = 2981.8283429154812;
        ref.dist = dist;
        EXPECT_LT(maxProjectionGap(c, ref), 1e-3);
    }
}

TEST(CameraFormats, RoundTripsEveryFormat) {
    test::TempDir dir;
    std::vector<io::NamedCamera> cams = {{"00000.jpg", sceauxCamera(0)}, {"00001.jpg", sceauxCamera(1)}};
    cams[1].camera.fy += 2.25;  // fx ≠ fy must survive every format
    auto distorted = cams;
    distorted[0].camera.dist = {-0.05, 0.01, -0.0003, 0.0002, 0.0};    // OPENCV in COLMAP
    distorted[1].camera.dist = {-0.05, 0.01, -0.0003, 0.0002, 0.001};  // FULL_OPENCV
    distorted.push_back({"00002.jpg", sceauxCamera(2)});               // PINHOLE
    struct Case {
        io::CameraFormat format;
        fs::path file;
        std::vector<io::NamedCamera> cameras;
    };
    const std::vector<Case> cases = {
        {io::CameraFormat::Json, dir / "c.json", {{"", distorted[1].camera}}},
        {io::CameraFormat::MeshLab, dir / "c.mlp", cams},
        {io::CameraFormat::Colmap, dir.path(), distorted},
        {io::CameraFormat::Metashape, dir / "c.xml", distorted},
    };
    for (const auto& [format, file, input] : cases) {
        SCOPED_TRACE(io::cameraFormatName(format));
        auto st = io::exportCameras(file, format, input);
        ASSERT_TRUE(st) << st.error().message;
        auto back = io::importCameras(file, format);
        ASSERT_TRUE(back) << back.error().message;
        ASSERT_EQ(back->size(), input.size());
        for (std::size_t i = 0; i < input.size(); ++i) {
            const auto& a = input[i].camera;
            const auto& b = (*back)[i].camera;
            EXPECT_EQ((*back)[i].image, input[i].image);
            EXPECT_EQ(a.width, b.width);
            EXPECT_EQ(a.height, b.height);
            EXPECT_NEAR(a.fx, b.fx, 1e-9);
            EXPECT_NEAR(a.fy, b.fy, 1e-9);
            EXPECT_NEAR(a.cx, b.cx, 1e-9);
            EXPECT_NEAR(a.cy, b.cy, 1e-9);
            for (int k = 0; k < 5; ++k) EXPECT_NEAR(a.dist[k], b.dist[k], 1e-9);
            EXPECT_LT((a.R - b.R).cwiseAbs().maxCoeff(), 1e-9);
            EXPECT_LT((a.t - b.t).cwiseAbs().maxCoeff(), 1e-9);
        }
    }
    EXPECT_TRUE(fs::exists(dir / "cameras.txt") && fs::exists(dir / "images.txt"));
    // Exporting to images.txt puts cameras.txt beside it.
    fs::create_directory(dir / "sub");
    ASSERT_TRUE(io::exportCameras(dir / "sub" / "images.txt", io::CameraFormat::Colmap, cams));
    EXPECT_TRUE(fs::exists(dir / "sub" / "cameras.txt"));
}

TEST(CameraFormats, ExportRefusesWhatTheFormatCannotHold) {
    test::TempDir dir;
    auto c = sceauxCamera(0);
    c.dist[0] = 0.01;
    auto mlp = io::exportCameras(dir / "c.mlp", io::CameraFormat::MeshLab, {{"a.jpg", c}});
    ASSERT_FALSE(mlp);
    expectContains(mlp.error().message, "distortion");
    EXPECT_FALSE(fs::exists(dir / "c.mlp"));
    auto json = io::exportCameras(dir / "c.json", io::CameraFormat::Json, {{"a", c}, {"b", c}});
    ASSERT_FALSE(json);
    expectContains(json.error().message, "one camera");
    auto colmap = io::exportCameras(dir / "out.txt", io::CameraFormat::Colmap, {{"a", c}});
    ASSERT_FALSE(colmap);
    expectContains(colmap.error().message, "images.txt");
}

TEST(CameraFormats, PickCameraByName) {
    auto cams = io::importCameras(kFiles / "sceaux.mlp", io::CameraFormat::MeshLab);
    ASSERT_TRUE(cams);
    auto byPath = io::pickCamera(*cams, "some/folder/00001.jpg");
    ASSERT_TRUE(byPath) << byPath.error().message;
    EXPECT_LT((byPath->center() - sceauxCamera(1).center()).norm(), 1e-9);
    EXPECT_TRUE(io::pickCamera(*cams, "00001.JPG"));                           // the extension is ignored
    EXPECT_FALSE(io::pickCamera({{"Photo.jpg", sceauxCamera(0)}, {"b.jpg", sceauxCamera(1)}}, "photo.jpg"));  // case-sensitive
    auto none = io::pickCamera(*cams, "IMG_9.jpg");
    ASSERT_FALSE(none);
    expectContains(none.error().message, "00000.jpg, 00001.jpg");
    expectContains(none.error().message, "image name");
    EXPECT_EQ(none.error().code, ErrorCode::AmbiguousCamera);  // the CLI adds "--image NAME" for this code
    auto unnamed = io::pickCamera(*cams, "");
    ASSERT_FALSE(unnamed);
    expectContains(unnamed.error().message, "2 cameras");
    auto one = io::pickCamera({{"", sceauxCamera(0)}}, "whatever.jpg");  // a JSON camera has no name
    EXPECT_TRUE(one);
}

TEST(CameraFormats, BadMeshLabProjects) {
    test::TempDir dir;
    const std::string good = test::readText(kFiles / "sceaux.mlp");
    auto write = [&](const std::string& text) {
        test::writeText(dir / "bad.mlp", text);
        return dir / "bad.mlp";
    };
    const auto truncated = importError(write(good.substr(0, good.size() / 2)), io::CameraFormat::MeshLab);
    expectContains(truncated, "bad.mlp:");
    expectContains(truncated, "not a well-formed XML");
    expectContains(importError(write(replaced(good, "FocalMm=\"7.4633208572887035\"", "")), io::CameraFormat::MeshLab),
                   "missing attribute FocalMm");
    expectContains(importError(write(replaced(good, "CameraType=\"0\"", "CameraType=\"1\"")), io::CameraFormat::MeshLab),
                   "orthographic");
    expectContains(importError(write(replaced(good, "LensDistortion=\"0 0\"", "LensDistortion=\"0.1 0\"")),
                               io::CameraFormat::MeshLab),
                   "LensDistortion");
    expectContains(importError(write(replaced(good, "0.9503663820433319 0.31084260006681147", "1.9503663820433319 0.31084260006681147")),
                               io::CameraFormat::MeshLab),
                   "not a rotation");
    expectContains(importError(write(replaced(good, "ViewportPx=\"2832 2128\"", "ViewportPx=\"2832 abc\"")),
                               io::CameraFormat::MeshLab),
                   "ViewportPx");
    expectContains(importError(write(replaced(good, "BinaryData=\"0\"", "BinaryData=\"1\"")), io::CameraFormat::MeshLab),
                   "binary");
    expectContains(importError(write("<document/>"), io::CameraFormat::MeshLab), "not a MeshLab project");
    expectContains(importError(write(""), io::CameraFormat::MeshLab), "not a well-formed XML");
    expectContains(importError(write("<MeshLabProject><RasterGroup/></MeshLabProject>"), io::CameraFormat::MeshLab),
                   "no raster camera");
    expectContains(importError(dir / "absent.mlp", io::CameraFormat::MeshLab), "no such file");
    // The line of the element is in the message.
    expectContains(importError(write(replaced(good, "CenterPx=\"1452.6358632578272 1002.4660611255465\" ", "")),
                               io::CameraFormat::MeshLab),
                   "bad.mlp:18: <VCGCamera>");
}

TEST(CameraFormats, BadColmapModels) {
    test::TempDir dir;
    const std::string images = test::readText(kFiles / "colmap" / "images.txt");
    const std::string cameras = test::readText(kFiles / "colmap" / "cameras.txt");
    auto write = [&](const std::string& c, const std::string& i) {
        test::writeText(dir / "cameras.txt", c);
        test::writeText(dir / "images.txt", i);
        return dir.path();
    };
    const auto fisheye = importError(write("1 OPENCV_FISHEYE 2832 2128 2985 1452 1125 0.1 0 0 0\n", images),
                                     io::CameraFormat::Colmap);
    expectContains(fisheye, "OPENCV_FISHEYE");
    expectContains(fisheye, "cameras.txt:1");
    expectContains(importError(write("1 FULL_OPENCV 2832 2128 2985 2985 1452 1125 0 0 0 0 0 0.1 0 0\n", images),
                               io::CameraFormat::Colmap),
                   "k4");
    expectContains(importError(write("1 PINHOLE 2832 2128 2985 2985 1452\n", images), io::CameraFormat::Colmap),
                   "takes 4 parameters");
    const auto missingId = importError(write(cameras, replaced(images, "1 images/00001.jpg", "5 images/00001.jpg")),
                                       io::CameraFormat::Colmap);
    expectContains(missingId, "CAMERA_ID 5");
    expectContains(missingId, "images.txt:7");
    expectContains(importError(write(cameras, replaced(images, "0.6223210556785916", "nan")), io::CameraFormat::Colmap),
                   "IMAGE_ID QW QX QY QZ");
    expectContains(importError(write(cameras, replaced(images, "0.6223210556785916", "2.6223210556785916")),
                               io::CameraFormat::Colmap),
                   "unit length");
    fs::remove(dir / "cameras.txt");
    test::writeText(dir / "cameras.bin", "binary");
    expectContains(importError(dir.path(), io::CameraFormat::Colmap), "model_converter");
    expectContains(importError(dir / "model.txt", io::CameraFormat::Colmap), "cameras.txt, images.txt or the folder");
}

TEST(CameraFormats, BadMetashapeFiles) {
    test::TempDir dir;
    const std::string good = test::readText(kFiles / "metashape_distorted_chunk.xml");
    auto write = [&](const std::string& text) {
        test::writeText(dir / "bad.xml", text);
        return dir / "bad.xml";
    };
    expectContains(importError(write(good.substr(0, good.size() - 40)), io::CameraFormat::Metashape),
                   "not a well-formed XML");
    expectContains(importError(write(replaced(good, "<f>2981.8283429154812</f>", "")), io::CameraFormat::Metashape),
                   "missing <f>");
    expectContains(importError(write(replaced(good, "<b1>3.5</b1>", "<b2>0.5</b2>")), io::CameraFormat::Metashape),
                   "b2");
    expectContains(importError(write(replaced(good, "type=\"frame\">", "type=\"fisheye\">")), io::CameraFormat::Metashape),
                   "fisheye");
    expectContains(importError(write(replaced(good, "sensor_id=\"0\" label=\"00000.jpg\"", "sensor_id=\"4\" label=\"00000.jpg\"")),
                               io::CameraFormat::Metashape),
                   "sensor 4");
    expectContains(importError(write(replaced(good, "<scale locked=\"false\">2.5", "<scale locked=\"false\">-2.5")),
                               io::CameraFormat::Metashape),
                   "scale must be positive");
    expectContains(importError(write(replaced(good, "0.9772683959379911 0.031675367028850994", "0.5 0.031675367028850994")),
                               io::CameraFormat::Metashape),
                   "not a rigid transform");
    expectContains(importError(write("<MeshLabProject/>"), io::CameraFormat::Metashape), "not a Metashape camera file");
}

namespace {

// An EXIF block (big-endian TIFF, IFD0 → Exif IFD) inside a minimal JPEG: SOI, APP1, EOI.
struct ExifTag {
    std::uint16_t tag, type;        // type 3 SHORT, 4 LONG, 5 RATIONAL
    std::uint32_t value, denominator = 1;
};

std::string exifJpeg(std::vector<ExifTag> tags) {
    std::string tiff;
    auto u16 = [&](std::uint32_t v) { tiff += char(v >> 8), tiff += char(v & 0xff); };
    auto u32 = [&](std::uint32_t v) { u16(v >> 16), u16(v & 0xffff); };
    tiff += "MM";
    u16(42), u32(8);
    u16(1), u16(0x8769), u16(4), u32(1), u32(26), u32(0);  // IFD0: the Exif IFD pointer
    std::uint32_t data = 26 + 2 + 12 * static_cast<std::uint32_t>(tags.size()) + 4;
    u16(static_cast<std::uint32_t>(tags.size()));
    std::string rationals;
    for (const auto& t : tags) {
        u16(t.tag), u16(t.type), u32(1);
        if (t.type == 3) u16(t.value), u16(0);
        else if (t.type == 4) u32(t.value);
        else {
            u32(data + static_cast<std::uint32_t>(rationals.size()));
            for (std::uint32_t v : {t.value, t.denominator})
                for (int shift : {24, 16, 8, 0}) rationals += char((v >> shift) & 0xff);
        }
    }
    u32(0);
    tiff += rationals;
    const std::string app1 = std::string("Exif\0\0", 6) + tiff;
    const std::size_t length = app1.size() + 2;
    return std::string("\xff\xd8\xff\xe1", 4) + char(length >> 8) + char(length & 0xff) + app1 + std::string("\xff\xd9", 2);
}

}  // namespace

TEST(ExifFocal, SceauxCopiesCarryNoExif) {
    // The shared sceaux photos were re-encoded without their EXIF (JFIF only): nothing to read.
    std::string how;
    EXPECT_FALSE(io::exifFocalPixels(test::dataPath("sceaux/images/00000.jpg"), 2832, 2128, &how));
}

TEST(ExifFocal, FromFocalPlaneResolutionAnd35mm) {
    test::TempDir dir;
    const double reference = 2985.33;  // the sceaux photogrammetric fx (Kodak Z612, 2832×2128)
    // A Z612-like EXIF: FocalLength 5.9 mm, a 5.75 mm wide sensor of 2832 px (FocalPlaneXResolution
    // in pixels per inch), 35 mm equivalent 35 mm.
    const std::uint32_t perInch = 2832u * 254u * 1000u / 575u;  // ×1000 / 100 as a rational
    test::writeText(dir / "plane.jpg", exifJpeg({{0x920a, 5, 59, 10},
                                                 {0xa002, 4, 2832},
                                                 {0xa003, 4, 2128},
                                                 {0xa20e, 5, perInch, 100},
                                                 {0xa210, 3, 2},
                                                 {0xa405, 3, 35}}));
    std::string how;
    auto f = io::exifFocalPixels(dir / "plane.jpg", 2832, 2128, &how);
    ASSERT_TRUE(f);
    std::cout << "EXIF focal (Z612-like EXIF): " << *f << " px (" << how << ")\n";
    EXPECT_NEAR(*f, 5.9 * perInch / 100.0 / 25.4, 1e-6);
    EXPECT_NEAR(*f, reference, 0.10 * reference);
    expectContains(how, "FocalPlaneXResolution");
    // A copy at half the size the EXIF describes: half the focal.
    auto half = io::exifFocalPixels(dir / "plane.jpg", 1416, 1064);
    ASSERT_TRUE(half);
    EXPECT_NEAR(*half, *f / 2, 1e-9 * *f);

    test::writeText(dir / "f35.jpg", exifJpeg({{0x920a, 5, 59, 10}, {0xa405, 3, 35}}));
    auto f35 = io::exifFocalPixels(dir / "f35.jpg", 2832, 2128, &how);
    ASSERT_TRUE(f35);
    std::cout << "EXIF focal (35 mm equivalent only): " << *f35 << " px (" << how << ")\n";
    EXPECT_NEAR(*f35, 35 * std::hypot(2832.0, 2128.0) / std::hypot(36.0, 24.0), 1e-9);
    EXPECT_NEAR(*f35, reference, 0.10 * reference);
    expectContains(how, "35mm");

    test::writeText(dir / "none.jpg", exifJpeg({{0x920a, 5, 59, 10}}));  // a focal but no sensor size
    EXPECT_FALSE(io::exifFocalPixels(dir / "none.jpg", 2832, 2128));
}

TEST(ExifFocal, NoneWithoutExif) {
    test::TempDir dir;
    test::writeText(dir / "plain.jpg", "not a jpeg");
    EXPECT_FALSE(io::exifFocalPixels(dir / "plain.jpg", 100, 100));
    EXPECT_FALSE(io::exifFocalPixels(dir / "absent.jpg", 100, 100));
}
