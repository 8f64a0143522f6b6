#include <gtest/gtest.h>

#include "io/atomic_file.h"
#include "io/project_file.h"
#include "model/light.h"
#include "support/test_support.h"
#include "synth/shapes.h"

using namespace relume;

namespace {
model::Project sampleProject() {
    model::Project p;
    p.name = "vase";
    p.meshFile = "mesh/vase.ply";
    p.views.push_back({"front", synth::lookAtCamera({0, 0, 5}, {0, 0, 0}, {0, 1, 0}, 64, 48, 30)});
    model::Photo ph;
    ph.id = 7;
    ph.file = "photos/0007_a.jpg";
    ph.originalName = "a.jpg";
    ph.lightLp = Eigen::Vector3d(0, 0.6, 0.8);
    ph.role = model::PhotoRole::Control;
    ph.status = model::PhotoStatus::Projected;
    p.photos.push_back(ph);
    p.settings.model = model::ReflectanceModel::Cubic;
    p.settings.propagation.enabled = false;
    p.settings.propagation.maxNormalAngleDeg = 20;
    p.nextPhotoId = 8;
    return p;
}
}  // namespace

TEST(ProjectFile, RoundTrip) {
    test::TempDir dir;
    ASSERT_TRUE(io::saveProject(dir.path(), sampleProject()));
    auto p = io::loadProject(dir.path());
    ASSERT_TRUE(p) << p.error().message;
    EXPECT_EQ(p->name, "vase");
    ASSERT_EQ(p->photos.size(), 1u);
    EXPECT_EQ(p->photos[0].role, model::PhotoRole::Control);
    EXPECT_EQ(p->photos[0].status, model::PhotoStatus::Projected);
    EXPECT_LT((*p->photos[0].lightLp - Eigen::Vector3d(0, 0.6, 0.8)).norm(), 1e-12);
    EXPECT_EQ(p->settings.model, model::ReflectanceModel::Cubic);
    EXPECT_FALSE(p->settings.propagation.enabled);
    EXPECT_EQ(p->settings.propagation.maxNormalAngleDeg, 20);
    EXPECT_EQ(p->settings.propagation.minCoverage, 0.5);
    EXPECT_EQ(p->nextPhotoId, 8);
}

TEST(ProjectFile, PropagationSettingsDefaultAndRange) {
    test::TempDir dir;
    auto j = io::projectToJson(sampleProject());
    j["settings"].erase("propagation");  // a project from before propagation: on, METHOD.md's values
    test::writeText(dir / "project.json", j.dump());
    auto old = io::loadProject(dir.path());
    ASSERT_TRUE(old) << old.error().message;
    EXPECT_TRUE(old->settings.propagation.enabled);
    EXPECT_EQ(old->settings.propagation.maxNormalAngleDeg, 30);
    j["settings"]["propagation"] = {{"enabled", true}, {"min_coverage", 1.5}};
    test::writeText(dir / "project.json", j.dump());
    auto bad = io::loadProject(dir.path());
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("settings.propagation out of range"), std::string::npos) << bad.error().message;
}

TEST(ProjectFile, NewerSchemaIsRefusedClearly) {
    test::TempDir dir;
    auto j = io::projectToJson(sampleProject());
    j["schema"] = model::Project::kSchemaVersion + 1;
    test::writeText(dir / "project.json", j.dump());
    auto p = io::loadProject(dir.path());
    ASSERT_FALSE(p);
    EXPECT_NE(p.error().message.find("newer Relume"), std::string::npos) << p.error().message;
}

TEST(ProjectFile, CorruptAndMissingManifests) {
    test::TempDir dir;
    auto missing = io::loadProject(dir.path());
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("not a Relume project"), std::string::npos);
    const std::string good = io::projectToJson(sampleProject()).dump();
    test::writeText(dir / "project.json", good.substr(0, good.size() / 2));
    auto truncated = io::loadProject(dir.path());
    ASSERT_FALSE(truncated);
    EXPECT_NE(truncated.error().message.find("corrupt or truncated"), std::string::npos);
    EXPECT_FALSE(io::loadProject(dir / "nothing-here"));
}

TEST(AtomicFile, ReplacesWholeOrNothing) {
    test::TempDir dir;
    ASSERT_TRUE(io::writeFileAtomic(dir / "f.txt", std::string_view("old")));
    ASSERT_TRUE(io::writeFileAtomic(dir / "f.txt", std::string_view("new content")));
    EXPECT_EQ(test::readText(dir / "f.txt"), "new content");
    // A failed write (target folder missing) reports the file and leaves no temporary behind.
    auto st = io::writeFileAtomic(dir / "missing" / "f.txt", std::string_view("x"));
    ASSERT_FALSE(st);
    EXPECT_NE(st.error().message.find("f.txt"), std::string::npos);
    int files = 0;
    for (auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
    EXPECT_EQ(files, 1);
}

TEST(AtomicFile, FullDiskKeepsTheOldContent) {
    test::TempDir dir;
    test::TmpfsMount mount(dir / "small", "16k");
    if (!mount.ok()) GTEST_SKIP() << "mounting a tmpfs needs root; this case runs in CI as root";
    ASSERT_TRUE(io::writeFileAtomic(dir / "small" / "m.json", std::string_view("{\"ok\":1}")));
    const std::string big(64 * 1024, 'x');
    auto st = io::writeFileAtomic(dir / "small" / "m.json", big);
    ASSERT_FALSE(st);
    EXPECT_NE(st.error().message.find("m.json"), std::string::npos);
    EXPECT_EQ(test::readText(dir / "small" / "m.json"), "{\"ok\":1}");
}

// Schema 1 kept world lights: they are read into the view's frame at the pose the view has.
// Schema 2 keeps the view-frame light and the sphere highlights it came from.
TEST(ProjectFile, LightsAreKeptInTheViewsFrameAndSchemaOneIsRead) {
    test::TempDir dir;
    model::Project p = sampleProject();
    p.photos[0].lightLp = Eigen::Vector3d(0.6, 0, 0.8);
    p.photos[0].lightSource = model::LightSource::Sphere;
    p.photos[0].highlights = {Eigen::Vector2d(12.25, 30.5), std::nullopt};
    auto j = io::projectToJson(p);
    EXPECT_EQ(j["schema"], 2);
    const auto world = model::lpToWorld(Eigen::Vector3d(0.6, 0, 0.8), p.views[0].camera);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(j["photos"][0]["light"][k].get<double>(), world[k], 1e-12) << "for scripts";
    test::writeText(dir / "project.json", j.dump());
    auto back = io::loadProject(dir.path());
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(*back->photos[0].lightLp, Eigen::Vector3d(0.6, 0, 0.8));
    ASSERT_EQ(back->photos[0].highlights.size(), 2u);
    EXPECT_EQ(*back->photos[0].highlights[0], Eigen::Vector2d(12.25, 30.5));
    EXPECT_FALSE(back->photos[0].highlights[1]);

    j["schema"] = 1;
    j["photos"][0].erase("light_lp");
    test::writeText(dir / "project.json", j.dump());
    auto old = io::loadProject(dir.path());
    ASSERT_TRUE(old) << old.error().message;
    EXPECT_LT((*old->photos[0].lightLp - Eigen::Vector3d(0.6, 0, 0.8)).norm(), 1e-12);
}

// A manifest from elsewhere cannot make Relume read or write outside the project folder.
TEST(ProjectFile, PathsAndNamesFromTheManifestStayInsideTheProject) {
    test::TempDir dir;
    const auto good = io::projectToJson(sampleProject());
    auto refused = [&](nlohmann::json j, const std::string& text) {
        test::writeText(dir / "project.json", j.dump());
        auto p = io::loadProject(dir.path());
        ASSERT_FALSE(p);
        EXPECT_NE(p.error().message.find(text), std::string::npos) << p.error().message;
    };
    for (const char* file : {"../outside.jpg", "/etc/passwd", "photos/../../x.jpg"}) {
        auto j = good;
        j["photos"][0]["file"] = file;
        refused(j, "not a path inside the project folder");
    }
    auto mesh = good;
    mesh["mesh"]["file"] = "../../m.ply";
    refused(mesh, "the mesh file");
    for (const char* name : {"../../evil", "/abs", "a/b", "..", ""}) {
        auto j = good;
        j["views"][0]["name"] = name;
        refused(j, "view name");
    }
    auto twice = good;
    twice["views"].push_back(twice["views"][0]);
    refused(twice, "two views are named");
}

// Hand-edited manifests (issue "Reliability": found by trying): each refused, naming what is wrong,
// where they were accepted and a photo silently dropped or left without its light.
TEST(ProjectFile, DuplicatedOrNegativeIdsAPhotoWithoutItsLightAndMissingKeysAreRefused) {
    test::TempDir dir;
    auto good = io::projectToJson(sampleProject());
    auto refused = [&](nlohmann::json j, const std::string& text) {
        test::writeText(dir / "project.json", j.dump());
        auto p = io::loadProject(dir.path());
        ASSERT_FALSE(p) << text;
        EXPECT_NE(p.error().message.find(text), std::string::npos) << p.error().message;
        EXPECT_EQ(p.error().message.find("[json.exception"), std::string::npos) << p.error().message;
    };
    auto twice = good;
    twice["photos"].push_back(twice["photos"][0]);
    twice["photos"][1]["file"] = "photos/0007_b.jpg";
    refused(twice, "two photos have id 7 (photos/0007_a.jpg and photos/0007_b.jpg): ids must be unique");
    for (int id : {-5, 0}) {
        auto negative = good;
        negative["photos"][0]["id"] = id;
        refused(negative, "photo " + std::to_string(id) + ": photo ids are positive integers");
    }
    auto noLight = good;
    noLight["photos"][0]["light_source"] = "lp";
    noLight["photos"][0].erase("light_lp");
    refused(noLight, "photo 7: its light (from lp) is marked ok but the manifest holds no direction");
    auto noViews = good;
    noViews.erase("views");
    refused(noViews, "the manifest is malformed: key 'views' not found");
    auto wrongType = good;
    wrongType["photos"][0]["view"] = "front";
    refused(wrongType, "a photo entry is malformed: type must be number");
    // A photo whose sphere gave no light keeps waiting, as before.
    auto failed = good;
    failed["photos"][0]["light_source"] = "sphere";
    failed["photos"][0]["light_status"] = "failed";
    failed["photos"][0].erase("light_lp");
    test::writeText(dir / "project.json", failed.dump());
    auto waiting = io::loadProject(dir.path());
    ASSERT_TRUE(waiting) << waiting.error().message;
    EXPECT_FALSE(waiting->photos[0].lightLp);
}
