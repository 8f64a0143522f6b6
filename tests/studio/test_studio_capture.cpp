// The Capture dock driven as an operator drives it: connect, the settings, the space bar, each shot
// in the photo strip with its light, live view with clipping and histogram, the screen blanked
// during an exposure, and the offer to release a camera the file manager holds. The camera is the
// fault-injecting one (support/fault_camera.h) behind the real camera thread; the libgphoto2 path
// itself is tested on the virtual camera (tests/capture/test_capture_vcamera.cpp).
#include <gtest/gtest.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QTest>
#include <QTimer>

#include "capture/capture_driver.h"
#include "capture/capture_fixture.h"
#include "capture_controller.h"
#include "engine.h"
#include "main_window.h"
#include "panels/capture_panel.h"
#include "panels/clipping.h"
#include "panels/photos_panel.h"
#include "studio/studio_test_support.h"
#include "support/fault_camera.h"

namespace relume {
namespace {
namespace fs = std::filesystem;

std::shared_ptr<test::FakeRig> sceneRig(int shots) {
    auto rig = std::make_shared<test::FakeRig>();
    const auto& scene = test::captureScene();
    for (int i = 0; i < shots; ++i)
        rig->shots.push_back({{{scene.jpegs[i].filename().string(), test::fileBytes(scene.jpegs[i].string())}}});
    return rig;
}

struct StudioWithCamera {
    test::TempDir dir{"relume-studio-capture"};
    fs::path project = dir / "p.relume";
    studio::MainWindow window;
    explicit StudioWithCamera(std::shared_ptr<test::FakeRig> rig) {
        { auto s = test::makeCaptureProject(project); }
        window.resize(1400, 900);
        window.show();
        // The space bar is a window shortcut: it needs the window active (no window manager here).
        window.activateWindow();
        QApplication::setActiveWindow(&window);
        EXPECT_TRUE(QTest::qWaitForWindowActive(&window));
        window.openProject(QString::fromStdString(project.string()));
        test::waitIdle(window.engine());
        window.capture()->setDriverFactory([rig] { return test::fakeDriver(rig); });
        window.capture()->setOptions(test::quickCameraOptions());
    }
    studio::CapturePanel& panel() { return *window.capturePanel(); }
    std::size_t photos() {
        auto p = window.engine().board()->project();
        return p->project.photos.size();
    }
};

TEST(StudioCapture, ConnectThenTheSpaceBarShootsAndEachShotLandsLitInTheStrip) {
    auto rig = sceneRig(4);
    rig->previewJpeg = test::fileBytes(test::captureScene().jpegs[5].string());
    StudioWithCamera s(rig);
    auto& panel = s.panel();
    ASSERT_TRUE(panel.connectButton()->isEnabled());
    QTest::mouseClick(panel.connectButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitFor([&] { return s.window.capture()->connected(); }, 10)) << panel.statusLabel()->text().toStdString();
    EXPECT_TRUE(panel.statusLabel()->text().contains("Fake Camera")) << panel.statusLabel()->text().toStdString();
    EXPECT_TRUE(panel.statusLabel()->text().contains("card")) << "where shots are kept";
    ASSERT_TRUE(test::waitFor([&] { return panel.settingBox("iso")->count() == 3; }, 5));
    EXPECT_EQ(panel.settingBox("iso")->currentText(), "100");

    const auto& scene = test::captureScene();
    for (std::size_t i = 0; i < 3; ++i) {
        QTest::keyClick(&s.window, Qt::Key_Space);
        ASSERT_TRUE(test::waitFor([&] {
            return s.photos() == i + 1 && panel.lastShotText()->text().contains(scene.jpegs[i].filename().string().c_str());
        }, 30)) << "shot " << i << ": " << panel.lastShotText()->text().toStdString();
        test::waitIdle(s.window.engine());
    }
    EXPECT_EQ(s.window.photos()->count(), 3);
    const auto project = s.window.engine().board()->project();
    for (std::size_t i = 0; i < 3; ++i) {
        const auto& p = project->project.photos[i];
        ASSERT_TRUE(p.lightLp) << p.originalName;
        EXPECT_LT(test::angleDeg(*p.lightLp, scene.truth[i]), test::kSphereLightToleranceDeg) << p.originalName;
    }
    ASSERT_TRUE(s.window.engine().board()->model()) << "refitted";
    EXPECT_FALSE(panel.lastShotLabel()->pixmap().isNull()) << "the last shot is shown";

    // Live view from the camera, with clipping and the histogram; a shot pauses it, then it goes on.
    panel.liveViewBox()->setChecked(true);
    ASSERT_TRUE(test::waitFor([&] { return panel.previewFrames() >= 5; }, 10));
    long total = 0;
    for (const auto& c : panel.histogram()->histogram())
        for (int v : c) total += v;
    EXPECT_GT(total, 0);
    EXPECT_FALSE(panel.previewLabel()->pixmap().isNull());
    QTest::mouseClick(panel.shootButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitFor([&] { return s.photos() == 4; }, 30));
    const int framesAfterShot = panel.previewFrames();
    EXPECT_TRUE(test::waitFor([&] { return panel.previewFrames() > framesAfterShot + 3; }, 10)) << "live view resumes";
    test::waitIdle(s.window.engine());
    s.window.grab().save(QString::fromStdString((test::artefactFolder() / "capture_dock.png").string()));
}

TEST(StudioCapture, TheScreenIsBlankedDuringAnExposureWhenAsked) {
    auto rig = sceneRig(1);
    rig->triggerDelayMs = 1500;  // a long exposure
    StudioWithCamera s(rig);
    auto& panel = s.panel();
    QTest::mouseClick(panel.connectButton(), Qt::LeftButton);
    ASSERT_TRUE(test::waitFor([&] { return s.window.capture()->connected(); }, 10));
    for (auto* box : panel.findChildren<QCheckBox*>())
        if (box->text().startsWith("Blank")) box->setChecked(true);
    ASSERT_TRUE(panel.blankDuringExposure());
    const auto blanks = [] {
        int n = 0;
        for (auto* w : QApplication::topLevelWidgets()) n += w->objectName() == "screenBlank" && w->isVisible();
        return n;
    };
    QTest::mouseClick(panel.shootButton(), Qt::LeftButton);
    EXPECT_TRUE(test::waitFor([&] { return blanks() > 0; }, 2)) << "a black window over the screen while exposing";
    ASSERT_TRUE(test::waitFor([&] { return s.photos() == 1; }, 30));
    EXPECT_TRUE(test::waitFor([&] { return blanks() == 0; }, 5)) << "gone once the shot's file came";
}

TEST(StudioCapture, ACameraHeldByTheFileManagerIsOfferedToBeReleased) {
    auto rig = sceneRig(1);
    rig->held = true;
    StudioWithCamera s(rig);
    // The offer is a modal question: read it and say no, from a timer (its exec() blocks the test).
    QString offered;
    QTimer answer;
    QObject::connect(&answer, &QTimer::timeout, [&] {
        if (auto* box = qobject_cast<QMessageBox*>(QApplication::activeModalWidget())) {
            offered = box->text();
            box->reject();
        }
    });
    answer.start(50);
    QTest::mouseClick(s.panel().connectButton(), Qt::LeftButton);
    EXPECT_TRUE(test::waitFor([&] { return !offered.isEmpty(); }, 15));
    EXPECT_TRUE(offered.contains("file manager")) << offered.toStdString();
    EXPECT_TRUE(s.panel().statusLabel()->text().contains("another program holds the camera"))
        << s.panel().statusLabel()->text().toStdString();
    EXPECT_FALSE(s.window.capture()->connected());
    EXPECT_EQ(s.photos(), 0u);
}

TEST(StudioCaptureUnits, ClippedPixelsArePaintedAndCounted) {
    QImage frame(10, 10, QImage::Format_RGB32);
    frame.fill(qRgb(100, 120, 140));
    for (int x = 0; x < 10; ++x) frame.setPixel(x, 0, qRgb(255, 200, 10));  // a blown highlight row
    double clipped = 0;
    const QImage marked = studio::withClipping(frame, &clipped);
    EXPECT_DOUBLE_EQ(clipped, 0.1);
    EXPECT_EQ(marked.pixel(3, 0), qRgb(255, 0, 0));
    EXPECT_EQ(marked.pixel(3, 5), qRgb(100, 120, 140));
    const auto h = studio::rgbHistogram(frame);
    EXPECT_EQ(h[0][100], 90);
    EXPECT_EQ(h[0][255], 10);
    EXPECT_EQ(h[2][140], 90);
}

}  // namespace
}  // namespace relume
