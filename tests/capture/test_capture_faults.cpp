// The capture against a camera that fails the way real ones do (support/fault_camera.h), beside the
// real libgphoto2 path (test_capture_vcamera.cpp): whatever fails, nothing partial reaches the
// project, each fault says what happened and what to do, and every other shot is kept.
#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "capture/capture_driver.h"
#include "capture/capture_fixture.h"
#include "capture/staging.h"
#include "io/image_io.h"
#include "support/fault_camera.h"

namespace relume {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Fault;

test::FakeFile sceneFile(std::size_t i, const std::string& name = "") {
    const auto& scene = test::captureScene();
    return {name.empty() ? scene.jpegs[i].filename().string() : name, test::fileBytes(scene.jpegs[i].string())};
}

std::shared_ptr<test::FakeRig> rigWith(std::vector<test::FakeShot> shots) {
    auto rig = std::make_shared<test::FakeRig>();
    rig->shots = std::move(shots);
    return rig;
}

// Files of a folder (recursively), for "nothing partial anywhere".
std::vector<std::string> filesUnder(const fs::path& folder) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : fs::recursive_directory_iterator(folder, ec))
        if (e.is_regular_file()) out.push_back(fs::relative(e.path(), folder).string());
    return out;
}

bool anyPartial(const fs::path& project) {
    for (const auto& f : filesUnder(project))
        if (f.ends_with(".partial")) return true;
    return false;
}

std::vector<std::string> photoNames(const pipeline::Session& s) {
    std::vector<std::string> names;
    for (const auto& p : s.project().photos) names.push_back(p.originalName);
    return names;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(CaptureFaults, EachFaultIsReportedAndTheOtherShotsKept) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({{{sceneFile(0)}},
                        {{sceneFile(1)}, Fault::DownloadFailsHalfway},
                        {{sceneFile(2)}, Fault::ZeroBytes},
                        {{sceneFile(3)}, Fault::BusyTwice},
                        {{sceneFile(4)}, Fault::CardFull},
                        {{sceneFile(5)}}});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    for (int i = 0; i < 6; ++i) capture.shoot();
    const auto& log = capture.log();

    // The good shots and the one that was busy twice are in, lit from the sphere and fitted.
    const auto& scene = test::captureScene();
    const std::vector<std::string> expected{scene.jpegs[0].filename().string(), scene.jpegs[3].filename().string(),
                                            scene.jpegs[5].filename().string()};
    EXPECT_EQ(photoNames(session), expected);
    ASSERT_EQ(log.shots.size(), 3u);
    const int truthIndex[] = {0, 3, 5};
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& r = log.shots[i];
        ASSERT_TRUE(r.status) << r.status.error().message;
        ASSERT_TRUE(r.light && r.light->lightLp) << r.file;
        EXPECT_LT(test::angleDeg(*r.light->lightLp, scene.truth[truthIndex[i]]), test::kSphereLightToleranceDeg) << r.file;
        EXPECT_GT(r.times.refit + r.times.projection, 0) << "refitted after the shot";
    }
    ASSERT_TRUE(session.snapshots()->model()) << "a model after the shots";
    EXPECT_EQ(session.snapshots()->model()->fit.vertexCount(), session.mesh().vertexCount());

    // Each fault in words that say what happened.
    ASSERT_EQ(log.fileErrors.size(), 2u);
    EXPECT_TRUE(contains(log.fileErrors[0].message, "Unspecified error")) << log.fileErrors[0].message;
    EXPECT_TRUE(contains(log.fileErrors[1].message, "empty file (0 bytes)")) << log.fileErrors[1].message;
    ASSERT_EQ(log.shotErrors.size(), 1u);
    EXPECT_EQ(log.shotErrors[0].code, ErrorCode::CardFull);
    EXPECT_TRUE(contains(log.shotErrors[0].message, "insert another card")) << log.shotErrors[0].message;
    EXPECT_EQ(log.lost, 0) << "an I/O error inside a download is not a lost camera";

    // Nothing partial anywhere; the card was the target, so nothing was deleted from the camera.
    EXPECT_FALSE(anyPartial(session.folder()));
    EXPECT_TRUE(fs::is_empty(capture::incomingFolder(session.folder())));
    EXPECT_EQ(rig->target, "Memory card");
    EXPECT_TRUE(rig->deleted.empty());
    EXPECT_TRUE(contains(log.targetNote, "card")) << log.targetNote;

    // Reopened, the project is what the run left.
    const auto names = photoNames(session);
    session = std::move(*pipeline::Session::open(dir / "p.relume"));
    EXPECT_EQ(photoNames(session), names);
}

TEST(CaptureFaults, CameraVanishingMidTransferIsRedetectedAndCaptureResumes) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({{{sceneFile(0)}}, {{sceneFile(1)}, Fault::VanishMidTransfer}, {{sceneFile(2)}}});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    for (int i = 0; i < 3; ++i) capture.shoot();
    const auto& log = capture.log();
    EXPECT_EQ(log.lost, 1);
    EXPECT_EQ(log.reconnected, 1);
    ASSERT_FALSE(log.shotErrors.empty());
    EXPECT_EQ(log.shotErrors[0].code, ErrorCode::CameraGone);
    EXPECT_TRUE(contains(log.shotErrors[0].message, "cable")) << log.shotErrors[0].message;
    // The loss is said before the shot's end: a client that shoots again on ShotFinished (as
    // `relume capture --auto` does) must not fire into a camera already gone.
    std::ptrdiff_t lostAt = -1, secondEndedAt = -1;
    for (std::size_t i = 0; i < log.events.size(); ++i) {
        if (std::holds_alternative<capture::CameraLost>(log.events[i]) && lostAt < 0) lostAt = i;
        if (const auto* f = std::get_if<capture::ShotFinished>(&log.events[i]); f && f->shot == 2) secondEndedAt = i;
    }
    ASSERT_GE(lostAt, 0);
    EXPECT_LT(lostAt, secondEndedAt);
    const auto& scene = test::captureScene();
    EXPECT_EQ(photoNames(session),
              (std::vector<std::string>{scene.jpegs[0].filename().string(), scene.jpegs[2].filename().string()}));
    EXPECT_FALSE(anyPartial(session.folder()));
}

TEST(CaptureFaults, ACameraBackButHeldByTheFileManagerIsSaidOnceAndTakenWhenFreed) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({{{sceneFile(0)}, Fault::VanishMidTransfer}, {{sceneFile(1)}}});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    rig->held = true;  // the desktop mounts it again at the re-plug
    capture.shoot(std::chrono::milliseconds(0));
    const auto heldSaid = [&] {
        int n = 0;
        for (const auto& e : capture.log().events)
            if (auto* l = std::get_if<capture::CameraLost>(&e); l && l->error.code == ErrorCode::CameraHeld) ++n;
        return n;
    };
    ASSERT_TRUE(capture.pumpUntil([&] { return heldSaid() > 0; }, 5s));
    EXPECT_TRUE(contains(std::get<capture::CameraLost>(capture.log().events.back()).error.message, "gio mount -s gphoto2"));
    capture.pump(300ms);
    EXPECT_EQ(heldSaid(), 1) << "said once, not at every look";
    rig->held = false;  // released
    ASSERT_TRUE(capture.pumpUntil([&] { return capture.log().connected; }, 5s));
    capture.shoot();
    EXPECT_EQ(photoNames(session), std::vector<std::string>{test::captureScene().jpegs[1].filename().string()});
}

TEST(CaptureFaults, RawJpegPairFitsTheRawAndKeepsTheJpegSkipped) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    const auto& scene = test::captureScene();
    auto linear = io::loadLinearImage(scene.jpegs[0]);
    ASSERT_TRUE(linear);
    test::writeLinearDng(dir / "shot.dng", linear->rgb);
    auto rig = rigWith({{{sceneFile(0, "DSC_0001.JPG"), {"DSC_0001.DNG", test::fileBytes((dir / "shot.dng").string())}}}});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    capture.shoot();
    ASSERT_EQ(session.project().photos.size(), 2u);
    const model::Photo* jpeg = nullptr;
    const model::Photo* dng = nullptr;
    for (const auto& p : session.project().photos) (p.originalName.ends_with(".JPG") ? jpeg : dng) = &p;
    ASSERT_TRUE(jpeg && dng);
    ASSERT_EQ(capture.log().shots.size(), 1u) << "only the RAW is processed";
    const auto& r = capture.log().shots[0];
    EXPECT_EQ(r.file, "DSC_0001.DNG");
    ASSERT_TRUE(r.status) << r.status.error().message;
    EXPECT_EQ(dng->role, model::PhotoRole::Fit);
    ASSERT_TRUE(dng->lightLp);
    EXPECT_LT(test::angleDeg(*dng->lightLp, scene.truth[0]), test::kSphereLightToleranceDeg);
    EXPECT_EQ(jpeg->role, model::PhotoRole::Skipped);
    EXPECT_FALSE(jpeg->lightLp) << "never lit: not used";
    ASSERT_EQ(capture.log().skipped.size(), 1u);
    EXPECT_TRUE(contains(capture.log().skipped[0], "RAW+JPEG")) << capture.log().skipped[0];
}

TEST(CaptureFaults, RawJpegPairWhoseRawCannotBeFittedFitsTheJpegInstead) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    const fs::path raw = fs::path(RELUME_TEST_SOURCE_DIR) / "data/raw/IMG_5952.CR2";
    auto rig = rigWith({{{{"IMG_5952.CR2", test::fileBytes(raw.string())}, sceneFile(0, "IMG_5952.JPG")}}});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    capture.shoot();
    ASSERT_EQ(session.project().photos.size(), 2u) << "both files of the pair are kept";
    const model::Photo* jpeg = nullptr;
    const model::Photo* cr2 = nullptr;
    for (const auto& p : session.project().photos) (p.originalName.ends_with(".JPG") ? jpeg : cr2) = &p;
    ASSERT_TRUE(jpeg && cr2);
    // The RAW went through LibRaw (decoded; its 3522×2348 frame is not this view's camera) and is
    // kept, marked; the pair's JPEG is fitted in its stead.
    ASSERT_EQ(capture.log().shots.size(), 2u);
    const auto& r = capture.log().shots[0];
    EXPECT_EQ(r.file, "IMG_5952.CR2");
    ASSERT_FALSE(r.status);
    EXPECT_TRUE(contains(r.status.error().message, "3522×2348")) << r.status.error().message;
    EXPECT_EQ(cr2->status, model::PhotoStatus::Failed);
    EXPECT_TRUE(fs::exists(session.folder() / cr2->file));
    EXPECT_TRUE(capture.log().skipped.empty());
    EXPECT_EQ(jpeg->role, model::PhotoRole::Fit);
    ASSERT_TRUE(capture.log().shots[1].status) << capture.log().shots[1].status.error().message;
    ASSERT_TRUE(jpeg->lightLp);
    EXPECT_LT(test::angleDeg(*jpeg->lightLp, test::captureScene().truth[0]), test::kSphereLightToleranceDeg);
}

TEST(CaptureFaults, WithoutACardEachShotIsDeletedOnlyAfterAVerifiedDownload) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({{{sceneFile(0)}}, {{sceneFile(1)}, Fault::DownloadFailsHalfway}, {{sceneFile(2)}}});
    rig->hasCard = false;
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    EXPECT_TRUE(contains(capture.log().targetNote, "deleted from its buffer")) << capture.log().targetNote;
    for (int i = 0; i < 3; ++i) capture.shoot();
    const auto& scene = test::captureScene();
    EXPECT_EQ(rig->deleted,
              (std::vector<std::string>{scene.jpegs[0].filename().string(), scene.jpegs[2].filename().string()}))
        << "the failed download stays on the camera";
}

TEST(CaptureFaults, BlockingCaptureWhereTheDriverLacksTriggerCollectsEveryFile) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({{{sceneFile(0), sceneFile(1)}}});
    rig->supportsTrigger = false;
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    capture.shoot();
    EXPECT_EQ(session.project().photos.size(), 2u) << "the first file from the capture call, the second from its event";
}

TEST(CaptureFaults, ShotsFromTheCamerasOwnButtonAreTakenWhileIdle) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({{{sceneFile(0)}}});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    capture.shoot();
    rig->pressButton(sceneFile(1, "DSC_BUTTON.JPG"));
    EXPECT_TRUE(capture.pumpUntil([&] { return capture.log().shots.size() == 2; }, 10s));
    EXPECT_EQ(session.project().photos.back().originalName, "DSC_BUTTON.JPG");
}

TEST(CaptureFaults, AnUnreadableFileFromTheCameraIsKeptMarkedAndSaysSo) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({{{{"DSC_BAD.JPG", std::vector<unsigned char>(5000, 0x42)}}}, {{sceneFile(1)}}});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    capture.shoot();
    capture.shoot();
    ASSERT_EQ(capture.log().shots.size(), 2u);
    EXPECT_FALSE(capture.log().shots[0].status);
    EXPECT_TRUE(contains(capture.log().shots[0].status.error().message, "DSC_BAD.JPG"))
        << capture.log().shots[0].status.error().message;
    EXPECT_EQ(session.project().photos[0].status, model::PhotoStatus::Failed);
    EXPECT_TRUE(capture.log().shots[1].status) << "the next shot is fine";
}

TEST(CaptureFaults, NoCameraAndTwoCamerasGetClearMessages) {
    auto none = capture::chooseCamera({}, "");
    ASSERT_FALSE(none);
    EXPECT_EQ(none.error().code, ErrorCode::NoCamera);
    EXPECT_TRUE(contains(none.error().message, "switch it on")) << none.error().message;
    const std::vector<capture::CameraInfo> two{{"Nikon DSC D750", "usb:001,004", "3001"},
                                               {"Nikon DSC D750", "usb:001,005", "3002"}};
    auto both = capture::chooseCamera(two, "");
    ASSERT_FALSE(both);
    EXPECT_EQ(both.error().code, ErrorCode::SeveralCameras);
    EXPECT_TRUE(contains(both.error().message, "3001@usb:001,004") && contains(both.error().message, "3002@usb:001,005"))
        << both.error().message;
    auto bySerial = capture::chooseCamera(two, "3002");
    ASSERT_TRUE(bySerial);
    EXPECT_EQ(bySerial->port, "usb:001,005");
    // Re-plugged on another port, a camera is still itself; another body of the same model is not.
    EXPECT_TRUE(two[0].sameCamera({"Nikon DSC D750", "usb:002,009", "3001"}));
    EXPECT_FALSE(two[0].sameCamera(two[1]));
}

TEST(CaptureFaults, RefusedSettingAndMissingLiveViewAreReported) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    auto rig = rigWith({});
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    capture.camera().writeSetting("iso", "12800");
    capture.camera().startLiveView();
    const capture::SettingWritten* written = nullptr;
    const capture::LiveViewStopped* stopped = nullptr;
    capture.pumpUntil([&] {
        for (const auto& e : capture.log().events) {
            if (auto* w = std::get_if<capture::SettingWritten>(&e)) written = w;
            if (auto* l = std::get_if<capture::LiveViewStopped>(&e)) stopped = l;
        }
        return written && stopped;
    }, 5s);
    ASSERT_TRUE(written && stopped);
    ASSERT_FALSE(written->status);
    EXPECT_EQ(written->status.error().code, ErrorCode::InvalidArgument);
    EXPECT_TRUE(contains(written->status.error().message, "12800")) << written->status.error().message;
    ASSERT_FALSE(stopped->reason);
    EXPECT_EQ(stopped->reason.error().code, ErrorCode::NotSupported);
}

TEST(CaptureFaults, DiskFillingDuringADownloadKeepsTheProjectAsItWas) {
    test::TempDir dir("relume-capture");
    test::TmpfsMount disk(dir / "disk", "96m");
    if (!disk.ok()) GTEST_SKIP() << "needs root to mount a small disk";
    auto session = test::makeCaptureProject(dir / "disk" / "p.relume");
    std::vector<unsigned char> big(2 << 20);
    std::mt19937 random(3);
    for (auto& b : big) b = static_cast<unsigned char>(random());
    auto rig = rigWith({{{{"DSC_BIG.JPG", big}}}});
    const fs::path filler = dir / "disk" / "filler.bin";
    rig->onDownload = [&] {  // another program fills the disk while the shot downloads
        std::ofstream out(filler, std::ios::binary);
        std::vector<char> block(1 << 20, 1);
        while (out.write(block.data(), block.size())) {}
    };
    test::CaptureDriver capture(session, test::fakeDriver(rig));
    ASSERT_TRUE(capture.connect());
    const auto before = test::snapshot(session.folder());
    capture.shoot();
    ASSERT_EQ(capture.log().fileErrors.size(), 1u);
    EXPECT_EQ(capture.log().fileErrors[0].code, ErrorCode::DiskFull);
    EXPECT_TRUE(contains(capture.log().fileErrors[0].message, "free space")) << capture.log().fileErrors[0].message;
    auto after = test::snapshot(session.folder());
    after.erase("incoming/");  // the staging folder itself stays, empty
    EXPECT_EQ(after, before) << "nothing partial left";
    EXPECT_TRUE(rig->deleted.empty()) << "the shot stays on the camera";
}

TEST(CaptureRecovery, CompleteStagedFilesAreRegisteredAndPartialOnesRemoved) {
    test::TempDir dir("relume-capture");
    auto session = test::makeCaptureProject(dir / "p.relume");
    const fs::path in = capture::incomingFolder(session.folder());
    fs::create_directories(in);
    const auto& scene = test::captureScene();
    fs::copy_file(scene.jpegs[0], in / ("00000000000000000001_v0_" + scene.jpegs[0].filename().string()));
    fs::copy_file(scene.jpegs[1], in / ("00000000000000000002_v0_DSC_CUT.JPG.partial"));
    pipeline::CaptureRun run(session, test::quickShotOptions(), {});
    const capture::Recovery r = run.recover();
    ASSERT_EQ(r.complete.size(), 1u);
    EXPECT_EQ(r.partialsRemoved, std::vector<std::string>{"00000000000000000002_v0_DSC_CUT.JPG.partial"});
    EXPECT_EQ(photoNames(session), std::vector<std::string>{scene.jpegs[0].filename().string()});
    EXPECT_TRUE(fs::is_empty(in));

    // A crash after the journal but before the staged file went: the same bytes are not taken twice.
    fs::copy_file(scene.jpegs[0], in / ("00000000000000000003_v0_" + scene.jpegs[0].filename().string()));
    const capture::Recovery again = run.recover();
    EXPECT_TRUE(again.complete.empty());
    EXPECT_EQ(session.project().photos.size(), 1u);
    EXPECT_TRUE(fs::is_empty(in));
}

}  // namespace
}  // namespace relume
