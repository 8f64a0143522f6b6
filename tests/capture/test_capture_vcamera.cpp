// The real libgphoto2 code path: libgphoto2 2.5.31's virtual USB camera (a Nikon D750 served by
// the real ptp2 driver), built by scripts/build-virtual-camera and put in front of Debian's
// library by this test's environment (capture_tests.cmake). It serves the JPEG in $VCAMERADIR:
// before each shot the test writes the next light's photo there, padded to the size the camera
// read when it started (it announces that size for every shot).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <fstream>
#include <sstream>

#include "capture/capture_driver.h"
#include "capture/capture_fixture.h"
#include "capture/gphoto_camera.h"
#include "support/fault_camera.h"

namespace relume {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;

// The folder the virtual camera serves, with shot `i` of the scene in it.
class ServedScene {
public:
    ServedScene() {
        const char* lib = std::getenv("LD_LIBRARY_PATH");
        EXPECT_TRUE(lib && std::string(lib).find("vcamera") != std::string::npos)
            << "the virtual camera is not in front of libgphoto2: build it with scripts/build-virtual-camera and run "
               "this test through ctest";
        const auto& scene = test::captureScene();
        for (const auto& j : scene.jpegs) m_size = std::max<std::size_t>(m_size, fs::file_size(j) + 64);
        fs::create_directories(m_dir / "DCIM");
        ::setenv("VCAMERADIR", m_dir.path().c_str(), 1);  // read once, when the camera is first opened
        serve(0);
    }
    void serve(std::size_t i) {
        const auto bytes = test::paddedJpeg(test::captureScene().jpegs[i], m_size);
        std::ofstream out(m_dir / "DCIM/served.jpg", std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
    std::size_t size() const { return m_size; }

private:
    test::TempDir m_dir{"relume-vcamera"};
    std::size_t m_size = 0;
};

TEST(VirtualCamera, EveryShotLandsWithItsLightAndTheModelIsRefittedAfterEach) {
    ServedScene served;
    test::TempDir dir("relume-vcapture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    pipeline::ShotOptions options = test::quickShotOptions();
    options.render = true;
    test::CaptureDriver capture(session, capture::gphotoDriver(), 0, options);
    ASSERT_TRUE(capture.connect()) << capture.log().connectError->message;
    const auto& scene = test::captureScene();
    const std::size_t n = scene.jpegs.size();
    std::uint64_t lastVersion = 0;
    for (std::size_t i = 0; i < n; ++i) {
        served.serve(i);
        capture.shoot();
        ASSERT_EQ(capture.log().shots.size(), i + 1) << "shot " << i;
        const auto& r = capture.log().shots.back();
        ASSERT_TRUE(r.status) << r.status.error().message;
        EXPECT_EQ(r.bytes, served.size());
        ASSERT_TRUE(r.light && r.light->lightLp);
        EXPECT_LT(test::angleDeg(*r.light->lightLp, scene.truth[i]), test::kSphereLightToleranceDeg) << "shot " << i;
        const auto model = session.snapshots()->model();
        ASSERT_TRUE(model);
        EXPECT_GT(model->version, lastVersion) << "refitted after shot " << i;
        lastVersion = model->version;
        EXPECT_FALSE(capture.run().processor().lastRender().empty());
        std::cout << "shot " << i + 1 << ": " << r.bytes << " bytes, download " << r.times.download * 1000
                  << " ms (" << r.bytes / r.times.download / 1e6 << " MB/s), register " << r.times.registered * 1000
                  << " ms\n";
    }
    EXPECT_EQ(session.project().photos.size(), n);
    EXPECT_GT(5 * session.snapshots()->model()->fit.count(fit::VertexState::Fitted), 2 * session.mesh().vertexCount())
        << "eight lights fit most of the half the camera sees";
    EXPECT_TRUE(capture.log().fileErrors.empty());
    EXPECT_TRUE(capture.log().shotErrors.empty());
    // The virtual D750 keeps shots in its RAM: each was deleted from it after its verified download.
    EXPECT_NE(capture.log().targetNote.find("deleted"), std::string::npos) << capture.log().targetNote;
    // Reopened: every shot is there with its light.
    auto reopened = pipeline::Session::open(dir / "p.relume", {.write = false});
    ASSERT_TRUE(reopened);
    for (const auto& p : reopened->project().photos) EXPECT_TRUE(p.lightLp) << p.originalName;
}

TEST(VirtualCamera, SettingsAreReadAndWrittenOneAtATimeAndARefusedValueSaysWhatItTakes) {
    ServedScene served;
    auto driver = capture::gphotoDriver();
    auto found = driver->detect();
    ASSERT_TRUE(found) << found.error().message;
    auto chosen = capture::chooseCamera(*found, "");
    ASSERT_TRUE(chosen) << chosen.error().message;
    EXPECT_EQ(chosen->model, "Nikon DSC D750");
    EXPECT_FALSE(chosen->serial.empty()) << "keyed by port and serial";
    auto camera = driver->open(*chosen);
    ASSERT_TRUE(camera) << camera.error().message;
    auto aperture = (*camera)->setting("aperture");
    ASSERT_TRUE(aperture) << aperture.error().message;
    EXPECT_EQ(aperture->name, "f-number");
    ASSERT_TRUE((*camera)->setSetting("aperture", "f/8"));
    EXPECT_EQ((*camera)->setting("aperture")->value, "f/8");
    auto refused = (*camera)->setSetting("aperture", "f/99");
    ASSERT_FALSE(refused);
    EXPECT_EQ(refused.error().code, ErrorCode::InvalidArgument);
    EXPECT_NE(refused.error().message.find("f/22"), std::string::npos) << refused.error().message;
    EXPECT_EQ((*camera)->setting("aperture")->value, "f/8") << "unchanged";
    auto iso = (*camera)->setting("iso");
    ASSERT_FALSE(iso);
    EXPECT_EQ(iso.error().code, ErrorCode::NotSupported);
    auto state = (*camera)->state();
    ASSERT_TRUE(state) << state.error().message;
    EXPECT_EQ(state->battery.value_or(""), "50%");
}

TEST(VirtualCamera, MissingLiveViewIsReportedAndCaptureStillWorks) {
    ServedScene served;
    test::TempDir dir("relume-vcapture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    test::CaptureDriver capture(session, capture::gphotoDriver());
    ASSERT_TRUE(capture.connect());
    capture.camera().startLiveView();
    const capture::LiveViewStopped* stopped = nullptr;
    capture.pumpUntil([&] {
        for (const auto& e : capture.log().events)
            if (auto* l = std::get_if<capture::LiveViewStopped>(&e)) stopped = l;
        return stopped != nullptr;
    }, 10s);
    ASSERT_TRUE(stopped);
    ASSERT_FALSE(stopped->reason);
    EXPECT_EQ(stopped->reason.error().code, ErrorCode::NotSupported) << stopped->reason.error().message;
    capture.shoot();
    EXPECT_EQ(session.project().photos.size(), 1u);
}

// The CLI end to end, on the same camera.
nlohmann::json lastJsonLine(const std::string& out, const std::string& event) {
    std::istringstream in(out);
    std::string line;
    nlohmann::json found;
    while (std::getline(in, line)) {
        auto j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded() && j.value("event", "") == event) found = j;
    }
    return found;
}

TEST(VirtualCameraCli, ListConfigAndCaptureWithJson) {
    ServedScene served;
    test::TempDir dir("relume-vcapture-cli");
    { auto s = test::makeCaptureProject(dir / "p.relume"); }
    auto list = test::runCli(RELUME_CLI, {"camera", "list", "--json"});
    ASSERT_EQ(list.exitCode, 0) << list.err;
    auto cameras = nlohmann::json::parse(list.out)["cameras"];
    ASSERT_EQ(cameras.size(), 1u);
    EXPECT_EQ(cameras[0]["model"], "Nikon DSC D750");

    auto set = test::runCli(RELUME_CLI, {"camera", "config", "--set", "aperture=f/5.6", "--set", "shutter=0.0500s", "--json"});
    ASSERT_EQ(set.exitCode, 0) << set.err;
    auto config = nlohmann::json::parse(set.out);
    for (const auto& s : config["settings"]) {
        if (s["key"] == "aperture") {
            EXPECT_EQ(s["value"], "f/5.6");
        }
        if (s["key"] == "shutter") {
            EXPECT_EQ(s["value"], "0.0500s");
        }
    }
    auto refused = test::runCli(RELUME_CLI, {"camera", "config", "--set", "aperture=f/99"});
    EXPECT_EQ(refused.exitCode, 1);
    EXPECT_EQ(refused.err.rfind("relume: error: --set aperture=f/99: ", 0), 0u) << refused.err;
    EXPECT_NE(refused.err.find("it takes: f/2.8"), std::string::npos) << refused.err;

    const std::string p = (dir / "p.relume").string();
    auto shot = test::runCli(RELUME_CLI, {"capture", p, "--view", "front", "--count", "2", "--auto", "--json"});
    ASSERT_EQ(shot.exitCode, 0) << shot.err;
    const auto first = lastJsonLine(shot.out, "shot");
    ASSERT_FALSE(first.is_null()) << shot.out << shot.err;
    EXPECT_EQ(first["light"]["status"], "ok");
    const auto& lp = first["light"]["light_lp"];
    const Eigen::Vector3d light(lp[0].get<double>(), lp[1].get<double>(), lp[2].get<double>());
    EXPECT_LT(test::angleDeg(light, test::captureScene().truth[0]), test::kSphereLightToleranceDeg);
    for (const char* stage : {"download", "register", "light", "projection", "refit", "render", "suggest", "total"})
        EXPECT_TRUE(first["seconds"].contains(stage)) << stage;
    EXPECT_FALSE(first["coverage"]["verdict"].get<std::string>().empty());
    EXPECT_TRUE(first["next_light"].contains("azimuth_deg"));
    EXPECT_EQ(lastJsonLine(shot.out, "done")["photos"], 2);
    EXPECT_EQ(lastJsonLine(shot.out, "connected")["camera"]["model"], "Nikon DSC D750");
}

TEST(VirtualCameraCli, AWatchFolderIsTakenFileByFileUpToTheCount) {
    test::TempDir dir("relume-vcapture-cli");
    { auto s = test::makeCaptureProject(dir / "p.relume"); }
    const fs::path in = dir / "card";
    fs::create_directories(in);
    const auto& scene = test::captureScene();
    for (int i = 0; i < 3; ++i) fs::copy_file(scene.jpegs[i], in / scene.jpegs[i].filename());
    auto r = test::runCli(RELUME_CLI, {"capture", (dir / "p.relume").string(), "--view", "front", "--watch", in.string(),
                                       "--count", "2", "--json", "--no-suggest"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(lastJsonLine(r.out, "done")["shots"], 2);
    EXPECT_EQ(lastJsonLine(r.out, "done")["photos"], 2);
    EXPECT_EQ(lastJsonLine(r.out, "shot")["light"]["status"], "ok");
    auto s = pipeline::Session::open(dir / "p.relume", {.write = false});
    ASSERT_TRUE(s);
    EXPECT_EQ(s->project().photos.size(), 2u);
    EXPECT_EQ(std::distance(fs::directory_iterator(in), fs::directory_iterator()), 3) << "the folder is never changed";
}

TEST(VirtualCameraCli, NoCameraIsAClearErrorAndTheProjectIsUnchanged) {
    test::TempDir dir("relume-vcapture-cli");
    { auto s = test::makeCaptureProject(dir / "p.relume"); }
    const auto before = test::snapshot(dir / "p.relume");
    // Debian's own libgphoto2, no virtual port: no camera.
    const std::string saved = std::getenv("LD_LIBRARY_PATH") ? std::getenv("LD_LIBRARY_PATH") : "";
    ::unsetenv("LD_LIBRARY_PATH");
    ::unsetenv("IOLIBS");
    ::unsetenv("CAMLIBS");
    auto r = test::runCli(RELUME_CLI, {"capture", (dir / "p.relume").string(), "--view", "front", "--count", "1", "--auto"});
    ::setenv("LD_LIBRARY_PATH", saved.c_str(), 1);
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("relume: error: no camera found: connect it by USB"), std::string::npos) << r.err;
    EXPECT_EQ(test::snapshot(dir / "p.relume"), before);
}

}  // namespace
}  // namespace relume
