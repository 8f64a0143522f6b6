#include <gtest/gtest.h>

#include "io/camera_json.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "io/mesh_io.h"
#include "pipeline/session.h"
#include "support/test_support.h"
#include "synth/acquisition.h"
#include "synth/shapes.h"

using namespace relume;
namespace fs = std::filesystem;

namespace {
// A small acquisition of a sphere on disk: mesh.ply, camera.json, lights.lp, 6 photos + 2 control.
struct Fixture {
    test::TempDir dir{"relume-session"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 6, 2, false);
    fs::path mesh = files.mesh;
    model::Camera view = *io::readCameraFile(files.camera);
    pipeline::Session project(const std::string& name = "p.relume") {
        auto s = pipeline::Session::create(dir / name, mesh);
        EXPECT_TRUE(s) << s.error().message;
        auto v = s->addView(view, "front");
        EXPECT_TRUE(v);
        return std::move(*s);
    }
};
}  // namespace

TEST(Session, CreateCopiesTheMeshAndRefusesToOverwrite) {
    Fixture f;
    auto s = pipeline::Session::create(f.dir / "a.relume", f.mesh);
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_TRUE(fs::exists(f.dir / "a.relume" / "project.json"));
    EXPECT_TRUE(fs::exists(f.dir / "a.relume" / "mesh" / "sphere.ply"));
    auto again = pipeline::Session::create(f.dir / "a.relume", f.mesh);
    ASSERT_FALSE(again);
    EXPECT_NE(again.error().message.find("already exists"), std::string::npos);
    auto badMesh = pipeline::Session::create(f.dir / "b.relume", f.dir / "missing.ply");
    ASSERT_FALSE(badMesh);
    EXPECT_FALSE(fs::exists(f.dir / "b.relume"));
    auto reopened = pipeline::Session::open(f.dir / "a.relume");
    ASSERT_TRUE(reopened) << reopened.error().message;
    EXPECT_EQ(reopened->mesh().vertexCount(), s->mesh().vertexCount());
}

TEST(Session, ViewsAreAddressedByNameOrIndex) {
    Fixture f;
    auto s = f.project();
    EXPECT_EQ(*s.resolveView("front"), 0);
    EXPECT_EQ(*s.resolveView("0"), 0);
    auto missing = s.resolveView("side");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("0 \"front\""), std::string::npos);
    const auto before = test::snapshot(s.folder());
    EXPECT_FALSE(s.addView(f.view, "front"));
    EXPECT_FALSE(s.addView(f.view, "12"));
    EXPECT_EQ(test::snapshot(s.folder()), before);
}

TEST(Session, BadPhotosLeaveTheProjectUnchanged) {
    Fixture f;
    auto s = f.project();
    const pipeline::LightSource lp{std::nullopt, f.files.lights};
    const auto before = test::snapshot(s.folder());
    auto expectRefused = [&](const std::vector<fs::path>& photos, const pipeline::LightSource& l,
                             const std::string& needle) {
        auto r = s.addPhotos(0, photos, l, model::PhotoRole::Fit);
        ASSERT_FALSE(r) << needle;
        EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
        EXPECT_EQ(test::snapshot(s.folder()), before) << needle;
        EXPECT_TRUE(s.project().photos.empty());
    };
    // A good photo first, then a bad one: nothing of the call may stay.
    const fs::path good = f.files.fitPhotos[0];
    cv::Mat small(10, 10, CV_32FC3, cv::Scalar(0.2, 0.2, 0.2));
    ASSERT_TRUE(io::writeSrgbPng(f.dir / "small.png", small));
    expectRefused({good, f.dir / "small.png"}, lp, "10×10");
    expectRefused({good, f.dir / "absent.png"}, lp, "absent.png");
    test::writeText(f.dir / "broken.png", test::readText(good).substr(0, 100));
    expectRefused({good, f.dir / "broken.png"}, lp, "broken.png");
    fs::copy_file(good, f.dir / "unlisted.png");
    expectRefused({good, f.dir / "unlisted.png"}, lp, "not listed");
    expectRefused({good}, {Eigen::Vector3d(0, 0, 0), std::nullopt}, "zero length");
    expectRefused({good}, {Eigen::Vector3d(0, NAN, 1), std::nullopt}, "not finite");
    test::writeText(f.dir / "bad.lp", "1\nphoto_000.png 0 0\n");
    expectRefused({good}, {std::nullopt, f.dir / "bad.lp"}, "bad.lp");
}

TEST(Session, IncrementalIngestEqualsTheBatchFit) {
    Fixture f;
    auto s = f.project();
    const pipeline::LightSource lp{std::nullopt, f.files.lights};
    auto added = s.addPhotos(0, f.files.fitPhotos, lp, model::PhotoRole::Fit);
    ASSERT_TRUE(added) << added.error().message;
    ASSERT_EQ(added->ids.size(), 6u);
    fit::FitResult last;
    for (int id : added->ids) {
        auto r = s.ingest(id);
        ASSERT_TRUE(r) << r.error().message;
        last = *r;
    }
    // Propagation (on by default) took part after every photo, as in the batch fit.
    EXPECT_GT(s.propagationReport().samples, 0u);
    auto reopened = pipeline::Session::open(s.folder());
    ASSERT_TRUE(reopened);
    pipeline::FitSummary summary;
    auto batch = reopened->fit(Job::quiet(), &summary);
    ASSERT_TRUE(batch) << batch.error().message;
    EXPECT_EQ(summary.photosUsed, 6u);
    EXPECT_EQ(summary.photosFromCache, 6u);  // ingest cached every projection
    EXPECT_GT(summary.fitted, 100u);
    for (std::size_t v = 0; v < last.vertexCount(); ++v) {
        ASSERT_EQ(last.state[v], batch->state[v]);
        for (int k = 0; k < 12; ++k) EXPECT_NEAR(last.coefficients[v][k], batch->coefficients[v][k], 1e-4);
    }
    EXPECT_EQ(reopened->project().photos[0].status, model::PhotoStatus::Projected);
}

TEST(Session, ReadOnlyAndFullFoldersFailCleanly) {
    Fixture f;
    test::TmpfsMount ro(f.dir / "ro", "4m");
    if (!ro.ok()) GTEST_SKIP() << "mounting a tmpfs needs root; this case runs in CI as root";
    {
        auto s = pipeline::Session::create(f.dir / "ro" / "p.relume", f.mesh);
        ASSERT_TRUE(s) << s.error().message;
    }
    ASSERT_TRUE(ro.remountReadOnly());
    auto s = pipeline::Session::open(f.dir / "ro" / "p.relume");
    ASSERT_TRUE(s);
    const auto before = test::snapshot(s->folder());
    auto v = s->addView(f.view, "front");
    ASSERT_FALSE(v);
    EXPECT_NE(v.error().message.find("project.json"), std::string::npos) << v.error().message;
    EXPECT_TRUE(s->project().views.empty());
    EXPECT_EQ(test::snapshot(s->folder()), before);

    // A folder with room for the manifest but not for the photos.
    const auto roomFor = fs::file_size(f.mesh) + 16384 + 2 * fs::file_size(f.files.fitPhotos[0]);
    test::TmpfsMount full(f.dir / "full", std::to_string(roomFor / 1024 + 1) + "k");
    ASSERT_TRUE(full.ok());
    auto p = pipeline::Session::create(f.dir / "full" / "p.relume", f.mesh);
    ASSERT_TRUE(p) << p.error().message;
    ASSERT_TRUE(p->addView(f.view, "front"));
    const auto beforeFull = test::snapshot(p->folder());
    auto added = p->addPhotos(0, f.files.fitPhotos, {std::nullopt, f.files.lights}, model::PhotoRole::Fit);
    ASSERT_FALSE(added) << "six photos should not fit where two do";
    EXPECT_EQ(test::snapshot(p->folder()), beforeFull);
}
