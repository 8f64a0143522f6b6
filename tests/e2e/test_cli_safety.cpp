// What must never happen to a project, end to end: an output written over the project's own files,
// a view name that becomes a path, a light value the project then refuses to read, two commands
// at once losing work. Each case: a clear message, and the project exactly as it was.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>
#include <set>
#include <thread>

#include "cli_run.h"
#include "io/project_lock.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using test::relumeJson;
using test::runRelume;

struct SafetyScene {
    test::TempDir dir{"relume-cli-safety"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 3, 160, 120, 20, 2, false);
};

SafetyScene& scene() {
    static SafetyScene s;
    return s;
}

// A project with one view "front", the scene's control photos and its first `fit` photos, fitted.
fs::path project(const std::string& name, int fit = 6) {
    const auto& s = scene();
    const fs::path p = s.dir / name;
    test::newFrontViewProject(p.string(), s.files);
    test::addFrontPhotos(p.string(), s.files, s.files.controlPhotos, true);
    if (fit == 0) return p;
    test::addFrontPhotos(p.string(), s.files, {s.files.fitPhotos.begin(), s.files.fitPhotos.begin() + fit});
    EXPECT_EQ(runRelume({"fit", p.string()}).exitCode, 0);
    return p;
}

void expectRefused(const fs::path& p, const std::vector<std::string>& args, const std::string& text) {
    const auto before = test::snapshot(p);
    const auto r = runRelume(args);
    EXPECT_EQ(r.exitCode, 1) << args[0] << ": " << r.out << r.err;
    EXPECT_EQ(r.err.rfind("relume: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find(text), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(p), before) << "the project changed after: " << r.err;
}

// The photo files of the project that its manifest names, and those it does not.
std::pair<std::size_t, std::size_t> photoFiles(const fs::path& p) {
    const auto manifest = json::parse(test::readText(p / "project.json"));
    std::set<std::string> named;
    for (const auto& ph : manifest["photos"]) named.insert(ph["file"].get<std::string>());
    std::size_t orphans = 0;
    for (const auto& e : fs::directory_iterator(p / "photos"))
        orphans += !named.contains("photos/" + e.path().filename().string());
    return {named.size(), orphans};
}

}  // namespace

TEST(CliSafety, OutputsNeverLandOnTheProjectsOwnFiles) {
    const fs::path p = project("outputs.relume");
    const std::string ps = p.string();
    const std::string photo = (p / "photos").string() + "/0003_" + scene().files.fitPhotos[0].filename().string();
    ASSERT_TRUE(fs::exists(photo));
    expectRefused(p, {"export", ps, "--ply", (p / "project.json").string()}, "its manifest");
    expectRefused(p, {"export", ps, "--ply", (p / "mesh" / "sphere.ply").string()}, "its mesh/ folder");
    expectRefused(p, {"export", ps, "--gltf", photo + ".glb"}, "its photos/ folder");
    expectRefused(p, {"export", ps, "--ply", (p / "." / "cache" / ".." / "project.json").string()}, "its manifest");
    expectRefused(p, {"export", ps, "--ply", ps}, "the project folder itself");
    expectRefused(p, {"export", ps, "--ply", (scene().dir / "same.out").string(), "--gltf", (scene().dir / "same.out").string()},
                  "name the same file");
    EXPECT_FALSE(fs::exists(scene().dir / "same.out"));
    expectRefused(p, {"render", ps, "--view", "front", "--light", "0,0,1", "--out", photo}, "its photos/ folder");
    expectRefused(p, {"coverage", ps, "--view", "front", "--image", (p / "project.json").string()}, "its manifest");
    expectRefused(p, {"validate", ps, "--maps", (p / "photos").string()}, "its photos/ folder");
    expectRefused(p, {"lights", ps, "--view", "front", "--export-lp", (p / "project.json").string()}, "its manifest");
    expectRefused(p, {"camera", "export", ps, "--view", "front", "--format", "colmap", "--out", (p / "mesh").string()},
                  "its mesh/ folder");
    expectRefused(p, {"align", ps, "--view", "front", "--refine", "none", "--overlay", (p / "project.lock").string()},
                  "its lock file");
    // Through a symbolic link outside the project, and a hard link to the manifest.
    fs::create_symlink(p / "project.json", scene().dir / "link.ply");
    expectRefused(p, {"export", ps, "--ply", (scene().dir / "link.ply").string()}, "its manifest");
    fs::create_hard_link(p / "project.json", scene().dir / "hard.ply");
    expectRefused(p, {"export", ps, "--ply", (scene().dir / "hard.ply").string()}, "hard link");
    // A folder of the user's own inside the project is fine, as are the default outputs.
    fs::create_directories(p / "exports");
    const auto ok = runRelume({"export", ps, "--ply", (p / "exports" / "model.ply").string()});
    EXPECT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_EQ(runRelume({"validate", ps, "--maps", (p / "cache" / "validation").string()}).exitCode, 0);
    EXPECT_EQ(runRelume({"info", ps}).exitCode, 0) << "the project still opens";
    // A default output folder that a link sends into photos/ is refused too.
    fs::remove_all(p / "cache" / "coverage");
    fs::create_directory_symlink(p / "photos", p / "cache" / "coverage");
    expectRefused(p, {"coverage", ps, "--view", "front"}, "its photos/ folder");
}

// An --image that cannot be written is an error before any work, not a warning and exit 0.
TEST(CliSafety, ACoverageImageThatCannotBeWrittenIsRefusedBeforeTheFit) {
    const fs::path p = project("unwritable.relume");
    const std::string ps = p.string();
    expectRefused(p, {"coverage", ps, "--view", "front", "--image", "/proc/x.png"}, "--image /proc/x.png: cannot write there (");
    const fs::path fine = scene().dir / "coverage-ok.png";
    const auto ok = runRelume({"coverage", ps, "--view", "front", "--image", fine.string()});
    EXPECT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_GT(fs::file_size(fine), 100u);
}

TEST(CliSafety, ViewNamesAreNamesNotPaths) {
    const fs::path p = project("names.relume", 3);
    const std::string ps = p.string();
    const std::string camera = scene().files.camera.string();
    for (const std::string name : {"/abs/x", "../../x", "a/b", "..", "a\\b", " padded", "tab\there"})
        expectRefused(p, {"add-view", ps, "--camera", camera, "--name", name}, "a view name");
    // A manifest from elsewhere whose view name is a path: refused on opening, nothing written.
    auto manifest = json::parse(test::readText(p / "project.json"));
    manifest["views"][0]["name"] = "../../evil";
    test::writeText(p / "project.json", manifest.dump(2));
    expectRefused(p, {"coverage", ps}, "a view name is a name, not a path");
    EXPECT_FALSE(fs::exists(scene().dir / "evil.png"));
    // ... and one whose photo file points out of the project.
    manifest["views"][0]["name"] = "front";
    manifest["photos"][0]["file"] = "../../../etc/passwd";
    test::writeText(p / "project.json", manifest.dump(2));
    expectRefused(p, {"fit", ps}, "is not a path inside the project folder");
}

TEST(CliSafety, ASymbolicLinkLeadingOutOfTheProjectIsRefused) {
    const fs::path p = project("links.relume", 2);
    const std::string ps = p.string();
    const auto manifest = json::parse(test::readText(p / "project.json"));
    const fs::path photo = p / manifest["photos"][0]["file"].get<std::string>();
    const fs::path outside = scene().dir / "outside";
    fs::create_directories(outside);

    // One photo made a link to a file elsewhere (the same bytes, so only the link is wrong).
    fs::copy_file(photo, outside / photo.filename(), fs::copy_options::overwrite_existing);
    fs::rename(photo, scene().dir / "kept.tmp");
    fs::create_symlink(outside / photo.filename(), photo);
    expectRefused(p, {"fit", ps}, "is a link to " + fs::canonical(outside / photo.filename()).string() + ", outside the project folder");
    expectRefused(p, {"info", ps}, "outside the project folder");
    fs::remove(photo);

    // The whole photos/ folder a link to a folder elsewhere.
    fs::rename(scene().dir / "kept.tmp", photo);
    fs::rename(p / "photos", outside / "photos");
    fs::create_directory_symlink(outside / "photos", p / "photos");
    expectRefused(p, {"fit", ps}, "outside the project folder");
    fs::remove(p / "photos");
    fs::rename(outside / "photos", p / "photos");

    // The mesh a link to /etc/passwd.
    const fs::path mesh = p / manifest["mesh"]["file"].get<std::string>();
    fs::rename(mesh, scene().dir / "mesh.tmp");
    fs::create_symlink("/etc/passwd", mesh);
    expectRefused(p, {"fit", ps}, "the mesh file \"" + manifest["mesh"]["file"].get<std::string>() + "\" is a link to /etc/passwd");
    fs::remove(mesh);
    fs::rename(scene().dir / "mesh.tmp", mesh);

    // A link that stays inside the project is a file of the project.
    fs::rename(photo, p / "photos" / "real.bin");
    fs::create_symlink("real.bin", photo);
    const auto fit = runRelume({"fit", ps});
    EXPECT_EQ(fit.exitCode, 0) << fit.err;
}

TEST(CliSafety, HugeLightValuesAreDirectionsAndNothingUnreadableIsStored) {
    const auto& s = scene();
    const fs::path p = s.dir / "huge.relume";
    const std::string ps = p.string();
    ASSERT_EQ(runRelume({"new", ps, "--mesh", s.files.mesh.string()}).exitCode, 0);
    ASSERT_EQ(runRelume({"add-view", ps, "--camera", s.files.camera.string(), "--name", "front"}).exitCode, 0);
    auto added = runRelume({"add-photo", ps, "--view", "front", "--light", "1e200,0,0", s.files.fitPhotos[0].string()});
    ASSERT_EQ(added.exitCode, 0) << added.err;
    test::writeText(s.dir / "huge.lp", "2\n" + s.files.fitPhotos[1].filename().string() + " 0 1e300 1e300\n" +
                                           s.files.fitPhotos[2].filename().string() + " 1e-300 0 1\n");
    added = runRelume({"add-photo", ps, "--view", "front", "--lp", (s.dir / "huge.lp").string(),
                       s.files.fitPhotos[1].string(), s.files.fitPhotos[2].string()});
    ASSERT_EQ(added.exitCode, 0) << added.err;
    ASSERT_EQ(runRelume({"lights", ps, "--set", "1=0,-1e200,1e200"}).exitCode, 0);
    const auto info = relumeJson({"info", ps, "--json"});
    const std::vector<Eigen::Vector3d> expected = {{0, -M_SQRT1_2, M_SQRT1_2}, {0, M_SQRT1_2, M_SQRT1_2}, {0, 0, 1}};
    ASSERT_EQ(info["photos"].size(), 3u);
    for (std::size_t i = 0; i < 3; ++i)
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(info["photos"][i]["light_lp"][k].get<double>(), expected[i][k], 1e-12) << i;
    const auto fit = runRelume({"fit", ps});
    EXPECT_EQ(fit.exitCode, 0) << fit.err;
    // What cannot be a direction is refused before anything is stored.
    expectRefused(p, {"add-photo", ps, "--view", "front", "--light", "1e-300,0,0", s.files.fitPhotos[3].string()},
                  "zero length");
    expectRefused(p, {"lights", ps, "--set", "1=0,0,1", "--set", "2=0,0,0"}, "zero length");
    expectRefused(p, {"lights", ps, "--set", "1=0,0,inf"}, "expected three numbers");
}

TEST(CliSafety, ColmapExportCreatesItsFolderAndSaysSo) {
    const fs::path p = project("colmap.relume", 1);
    const fs::path out = scene().dir / "missing" / "B.colmap";
    const auto r = runRelume({"camera", "export", p.string(), "--view", "front", "--format", "colmap", "--out", out.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("wrote the camera of view \"front\""), std::string::npos) << r.out;
    EXPECT_TRUE(fs::exists(out / "cameras.txt"));
    EXPECT_TRUE(fs::exists(out / "images.txt"));
    test::writeText(scene().dir / "afile", "x");
    const auto bad = runRelume({"camera", "export", p.string(), "--view", "front", "--format", "colmap", "--out",
                                (scene().dir / "afile").string()});
    EXPECT_EQ(bad.exitCode, 1);
    EXPECT_EQ(bad.err.find(scene().dir.path().string() + "/afile: " + scene().dir.path().string()), std::string::npos)
        << "the path once, not twice: " << bad.err;
    EXPECT_NE(bad.err.find("cannot write the COLMAP model to"), std::string::npos) << bad.err;
}

// Two add-photo runs at once: the second waits for the first and adds to what the first saved.
TEST(CliSafety, TwoWritersAtOnceLoseNothing) {
    const fs::path p = project("two.relume", 0);
    const std::string ps = p.string();
    const auto& s = scene();
    auto addHalf = [&](std::size_t from, int* code) {
        std::vector<std::string> args = {"--wait", "120", "add-photo", ps, "--view", "front", "--lp", s.files.lights.string()};
        for (std::size_t i = from; i < from + 10; ++i) args.push_back(s.files.fitPhotos[i].string());
        *code = runRelume(args).exitCode;
    };
    int first = -1, second = -1;
    std::thread a(addHalf, 0, &first), b(addHalf, 10, &second);
    a.join();
    b.join();
    EXPECT_EQ(first, 0);
    EXPECT_EQ(second, 0);
    const auto [named, orphans] = photoFiles(p);
    EXPECT_EQ(named, 22u) << "2 control photos and both runs' 10";
    EXPECT_EQ(orphans, 0u);

    // A fit and an add-photo at once: the fit's manifest does not replace the additions.
    int fitCode = -1, addCode = -1;
    std::thread fit([&] { fitCode = runRelume({"--wait", "120", "fit", ps}).exitCode; });
    std::thread more([&] {
        addCode = runRelume({"--wait", "120", "add-photo", ps, "--view", "front", "--light", "0,0,1",
                             s.files.fitPhotos[0].string(), s.files.fitPhotos[1].string()})
                      .exitCode;
    });
    fit.join();
    more.join();
    EXPECT_EQ(fitCode, 0);
    EXPECT_EQ(addCode, 0);
    EXPECT_EQ(photoFiles(p).first, 24u);
    EXPECT_EQ(photoFiles(p).second, 0u);
}

// A writer that holds the project: a second one waits, then refuses naming it; once it is gone
// (also killed, without releasing), the project is free again.
TEST(CliSafety, ABusyProjectNamesItsHolderAndADeadOneIsTakenOver) {
    const fs::path p = project("busy.relume", 1);
    const std::string ps = p.string();
    const std::string photo = scene().files.fitPhotos[5].string();
    {
        auto held = io::ProjectLock::acquire(p, "relume fit busy.relume", 0);
        ASSERT_TRUE(held) << held.error().message;
        // Held by this process: a child refuses after its wait.
        expectRefused(p, {"--wait", "0.3", "add-photo", ps, "--view", "front", "--light", "0,0,1", photo},
                      "is being changed by \"relume fit busy.relume\" (pid " + std::to_string(::getpid()));
        // Readers do not wait for writers.
        EXPECT_EQ(runRelume({"info", ps}).exitCode, 0);
    }
    {
        // A `new` into a folder another process is making is refused and leaves it to that process.
        const fs::path other = scene().dir / "being-made.relume";
        fs::create_directories(other);
        auto held = io::ProjectLock::acquire(other, "relume new being-made.relume", 0);
        ASSERT_TRUE(held);
        const auto before = test::snapshot(other);
        const auto r = runRelume({"--wait", "0.2", "new", other.string(), "--mesh", scene().files.mesh.string()});
        EXPECT_EQ(r.exitCode, 1);
        EXPECT_NE(r.err.find("already exists"), std::string::npos) << r.err;
        EXPECT_EQ(test::snapshot(other), before);
    }
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        auto held = io::ProjectLock::acquire(p, "relume align busy.relume", 0);
        ::kill(::getpid(), SIGKILL);  // dies holding it
        ::_exit(held ? 0 : 1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const auto holder = io::ProjectLock::readHolder(p);
    ASSERT_TRUE(holder);
    EXPECT_EQ(holder->pid, child);
    const auto r = runRelume({"--wait", "0", "add-photo", ps, "--view", "front", "--light", "0,0,1", photo});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("\"relume align busy.relume\" (pid " + std::to_string(child) + ") ended without finishing"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(photoFiles(p).first, 4u);
}
