#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "io/camera_json.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "io/mesh_io.h"
#include "model/light.h"
#include "pipeline/light_detection.h"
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

TEST(Session, ADamagedOrForeignSampleCacheIsRebuiltNeverRead) {
    Fixture f;
    auto s = f.project();
    auto added = s.addPhotos(0, f.files.fitPhotos, {std::nullopt, f.files.lights}, model::PhotoRole::Fit);
    ASSERT_TRUE(added) << added.error().message;
    auto clean = s.fit(Job::quiet());
    ASSERT_TRUE(clean) << clean.error().message;
    const fs::path samples = f.dir / "p.relume" / "cache" / "samples";
    const auto cacheOf = [&](int i) { return samples / ("photo_" + std::to_string(added->ids[i]) + ".bin"); };

    // Four caches spoiled as a disk, a copy or a hand would: 400 bytes flipped in the colours
    // (same size, so only the checksum can tell), cut short, emptied, another photo's put in its place.
    std::string bytes = test::readText(cacheOf(0));
    ASSERT_GT(bytes.size(), 900u);  // so that the 400 bytes before the checksum are colours
    for (std::size_t i = 0; i < 400; ++i) bytes[bytes.size() - 5 - i] ^= 0x5a;
    test::writeText(cacheOf(0), bytes);
    const std::string second = test::readText(cacheOf(1));
    test::writeText(cacheOf(1), second.substr(0, second.size() / 2));
    test::writeText(cacheOf(2), "");
    fs::copy_file(cacheOf(4), cacheOf(3), fs::copy_options::overwrite_existing);

    auto reopened = pipeline::Session::open(s.folder());
    ASSERT_TRUE(reopened);
    pipeline::FitSummary summary;
    auto again = reopened->fit(Job::quiet(), &summary);
    ASSERT_TRUE(again) << again.error().message;
    EXPECT_EQ(summary.photosUsed, 6u);
    EXPECT_EQ(summary.photosFromCache, 2u) << "the four spoiled caches were projected again";
    std::size_t changed = 0;
    for (std::size_t v = 0; v < clean->vertexCount(); ++v) {
        bool same = clean->state[v] == again->state[v];
        for (int k = 0; k < 12; ++k) same = same && clean->coefficients[v][k] == again->coefficients[v][k];
        changed += !same;
    }
    EXPECT_EQ(changed, 0u) << "vertices whose model changed";
    // And the rebuilt caches are whole again: a third fit reads all six.
    auto third = pipeline::Session::open(s.folder());
    ASSERT_TRUE(third);
    ASSERT_TRUE(third->fit(Job::quiet(), &summary));
    EXPECT_EQ(summary.photosFromCache, 6u);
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
    // Writing needs the project's lock, which a read-only medium cannot hold: refused up front.
    const auto before = test::snapshot(f.dir / "ro" / "p.relume");
    auto w = pipeline::Session::open(f.dir / "ro" / "p.relume");
    ASSERT_FALSE(w);
    EXPECT_NE(w.error().message.find("writable"), std::string::npos) << w.error().message;
    // Read, it opens; a change is refused and nothing is written.
    auto s = pipeline::Session::open(f.dir / "ro" / "p.relume", {.write = false});
    ASSERT_TRUE(s) << s.error().message;
    auto v = s->addView(f.view, "front");
    ASSERT_FALSE(v);
    EXPECT_NE(v.error().message.find("opened for reading"), std::string::npos) << v.error().message;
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

// A light is kept as measured, in its view's frame: a new pose turns its world direction with the
// camera, and a sphere light is read again from its highlight through the new intrinsics.
TEST(Session, LightsFollowTheirViewsCamera) {
    Fixture f;
    auto s = f.project();
    const pipeline::LightSource lp{std::nullopt, f.files.lights};
    ASSERT_TRUE(s.addPhotos(0, {f.files.fitPhotos[0]}, lp, model::PhotoRole::Fit));
    const Eigen::Vector3d lightLp = *s.project().photos[0].lightLp;
    model::Camera turned = f.view;
    const Eigen::Matrix3d turn(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()));
    turned.R = f.view.R * turn;  // the camera turned about the world's y axis
    ASSERT_TRUE(s.setCamera(0, turned, "test"));
    EXPECT_EQ(*s.project().photos[0].lightLp, lightLp);
    const Eigen::Vector3d world = *model::worldLight(s.project(), s.project().photos[0]);
    EXPECT_LT((world - turn.transpose() * model::lpToWorld(lightLp, f.view)).norm(), 1e-12);

    // A sphere light (as a detection stores it: its highlight on the view's sphere): its direction
    // follows a change of focal.
    const fs::path folder = s.folder();
    auto j = nlohmann::json::parse(test::readText(folder / "project.json"));
    j["views"][0]["spheres"] = {{{"center", {70, 60}}, {"radius", 12}, {"ellipse", nullptr}}};
    j["photos"][0]["light_source"] = "sphere";
    j["photos"][0]["light_highlights"] = {{66, 57}};
    test::writeText(folder / "project.json", j.dump());
    auto sphere = pipeline::Session::open(folder);
    ASSERT_TRUE(sphere) << sphere.error().message;
    model::Camera longer = turned;
    longer.fx *= 1.2, longer.fy *= 1.2;
    ASSERT_TRUE(sphere->setCamera(0, longer, "test"));
    const auto expected = pipeline::lightFromHighlights({Eigen::Vector2d(66, 57)}, sphere->project().views[0].spheres, longer);
    ASSERT_TRUE(expected);
    EXPECT_LT((*sphere->project().photos[0].lightLp - *expected).norm(), 1e-12);
    const auto atTurned = pipeline::lightFromHighlights({Eigen::Vector2d(66, 57)}, sphere->project().views[0].spheres, turned);
    EXPECT_GT((*expected - *atTurned).norm(), 1e-3) << "the case needs the focal to matter";
    auto reopened = pipeline::Session::open(folder);
    ASSERT_TRUE(reopened);
    EXPECT_LT((*reopened->project().photos[0].lightLp - *expected).norm(), 1e-12);
    // New outlines: the highlights found in the old ones no longer pair with them; a new focal
    // then keeps the light (relume lights finds it again).
    ASSERT_TRUE(reopened->setSpheres(0, {model::SphereOutline::circle({50, 40}, 10)}));
    EXPECT_TRUE(reopened->project().photos[0].highlights.empty());
    ASSERT_TRUE(reopened->setCamera(0, turned, "test"));
    EXPECT_LT((*reopened->project().photos[0].lightLp - *expected).norm(), 1e-12);
}
