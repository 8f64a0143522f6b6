// Relume Studio driven as a user drives it, on a real X server (Xvfb, Mesa llvmpipe): the new
// project wizard, photos dropped on the window, the light dial dragged, every display mode, a
// role changed from the photos' context menu, undo and redo, export; cancelling a fit; the GUI
// thread's responsiveness during a fit; a kill -9 while photos come in.
#include <gtest/gtest.h>

#include <QAction>
#include <QApplication>
#include <QComboBox>
#include <QElapsedTimer>
#include <QLineEdit>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QProcess>
#include <QPushButton>
#include <QRadioButton>
#include <QSettings>
#include <QSignalSpy>
#include <QTableWidget>
#include <QTest>
#include <QTimer>
#include <QUrl>
#include <csignal>
#include <fstream>

#include "e2e/cli_run.h"
#include "engine.h"
#include "io/journal.h"
#include "io/lp_file.h"
#include "main_window.h"
#include "new_project_wizard.h"
#include "panels/light_dial.h"
#include "panels/photos_panel.h"
#include "pipeline/session.h"
#include "studio/studio_test_support.h"
#include "studio_resources.h"
#include "undo_adapter.h"
#include "viewport/viewport.h"

namespace fs = std::filesystem;

namespace relume {
namespace {

using studio::DisplayMode;
using studio::MainWindow;

// Milliseconds this thread has spent runnable but waiting for a core (Linux schedstat), 0 where
// the kernel does not say: a stall the machine's other load causes, not one the studio causes.
double runQueueWaitMs() {
    std::ifstream in("/proc/thread-self/schedstat");
    unsigned long long runNs = 0, waitNs = 0;
    if (!(in >> runNs >> waitNs)) return 0;
    return waitNs / 1e6;
}

std::shared_ptr<const pipeline::ProjectSnapshot> projectOf(MainWindow& w) { return w.engine().board()->project(); }

// A project made with the CLI from the demo acquisition: one view, the fit photos with their lights.
fs::path cliProject(const test::TempDir& dir, std::size_t photos = 8) {
    const auto& a = test::demoAcquisition();
    const fs::path project = dir / "cli.relume";
    EXPECT_EQ(test::runRelume({"new", project.string(), "--mesh", a.mesh.string()}).exitCode, 0);
    EXPECT_EQ(test::runRelume({"add-view", project.string(), "--camera", a.camera.string(), "--name", "front"}).exitCode, 0);
    std::vector<std::string> args = {"add-photo", project.string(), "--view", "front", "--lp", a.lights.string()};
    for (std::size_t i = 0; i < std::min(photos, a.fitPhotos.size()); ++i) args.push_back(a.fitPhotos[i].string());
    EXPECT_EQ(test::runRelume(args).exitCode, 0);
    std::vector<std::string> control = {"add-photo", project.string(), "--view", "front", "--control", "--lp", a.lights.string()};
    for (const auto& p : a.controlPhotos) control.push_back(p.string());
    EXPECT_EQ(test::runRelume(control).exitCode, 0);
    return project;
}

void dropFiles(QWidget& target, const std::vector<fs::path>& files) {
    QMimeData mime;
    QList<QUrl> urls;
    for (const auto& f : files) urls << QUrl::fromLocalFile(QString::fromStdString(f.string()));
    mime.setUrls(urls);
    const QPoint at = target.rect().center();
    QDragEnterEvent enter(at, Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&target, &enter);
    ASSERT_TRUE(enter.isAccepted());
    QDropEvent drop(QPointF(at), Qt::CopyAction, &mime, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(&target, &drop);
}

QImage grab(studio::Viewport& v) {
    v.invalidate();
    return v.grabFramebuffer();
}

// ---- The viewport equals `relume render` ----

TEST(StudioViewport, EqualsRelumeRenderForTheSameCameraAndLight) {
    test::TempDir dir("relume-studio-render");
    const fs::path project = cliProject(dir);
    int compared = 0;
    for (const std::string light : {"0.3,0.4,0.87", "-0.6,0.2,0.77", "0,0,1"}) {
        const fs::path ref = dir / ("ref" + std::to_string(compared) + ".png");
        const fs::path shot = test::artefactFolder() / ("viewport_relit_" + std::to_string(compared) + ".png");
        ASSERT_EQ(test::runRelume({"render", project.string(), "--view", "front", "--light", light, "--out", ref.string()}).exitCode, 0);
        const auto r = test::runCli(RELUME_STUDIO, {project.string(), "--view", "front", "--light", light, "--screenshot", shot.string()});
        ASSERT_EQ(r.exitCode, 0) << r.err;
        EXPECT_NE(r.out.find("gpu renderer"), std::string::npos) << r.out;  // the GL 4.3 path, not the fallback
        const auto d = test::compareOnObject(QImage(QString::fromStdString(shot.string())), QImage(QString::fromStdString(ref.string())), 8);
        EXPECT_GT(d.pixels, 5000u);
        EXPECT_LE(d.mean, 2.0) << "light " << light;
        EXPECT_LE(d.shareAbove, 0.01) << "light " << light;
        ++compared;
    }
    // The CPU renderer's fallback draws the same frame.
    const fs::path ref = dir / "ref_cpu.png", shot = test::artefactFolder() / "viewport_relit_cpu.png";
    ASSERT_EQ(test::runRelume({"render", project.string(), "--view", "0", "--light", "0.3,0.4,0.87", "--out", ref.string()}).exitCode, 0);
    const auto r = test::runCli(RELUME_STUDIO, {project.string(), "--light", "0.3,0.4,0.87", "--cpu-render", "--screenshot", shot.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.out.find("cpu renderer"), std::string::npos) << r.out;
    const auto d = test::compareOnObject(QImage(QString::fromStdString(shot.string())), QImage(QString::fromStdString(ref.string())), 8);
    EXPECT_LE(d.mean, 2.0);
    EXPECT_LE(d.shareAbove, 0.01);
}

// Without OpenGL 4.3 (Mesa told to offer 3.3 at most) the studio says so and draws with the CPU
// renderer, the same frame as `relume render`.
TEST(StudioViewport, WithoutOpenGL43SaysSoAndTheCpuRendererDrawsTheSameFrame) {
    test::TempDir dir("relume-studio-gl33");
    const fs::path project = cliProject(dir);
    const fs::path ref = dir / "ref.png", shot = test::artefactFolder() / "viewport_gl33.png";
    ASSERT_EQ(test::runRelume({"render", project.string(), "--view", "0", "--light", "0.3,0.4,0.87", "--out", ref.string()}).exitCode, 0);
    const test::ScopedEnv gl33("MESA_GL_VERSION_OVERRIDE", "3.3");
    const auto r = test::runCli(RELUME_STUDIO, {project.string(), "--light", "0.3,0.4,0.87", "--screenshot", shot.string()});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_NE(r.err.find("the display gives OpenGL 3.3, not the 4.3 core profile"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("cpu renderer"), std::string::npos) << r.out;
    const auto d = test::compareOnObject(QImage(QString::fromStdString(shot.string())), QImage(QString::fromStdString(ref.string())), 8);
    EXPECT_GT(d.pixels, 5000u);
    EXPECT_LE(d.mean, 2.0);
    EXPECT_LE(d.shareAbove, 0.01);
}

// Started with no display, the studio says what to do (exit 2) instead of Qt's abort and core
// dump; --help and --version need no display.
TEST(StudioStartup, WithoutADisplaySaysWhatToDoAndHelpStillWorks) {
    const test::ScopedEnv noX("DISPLAY", nullptr), noWayland("WAYLAND_DISPLAY", nullptr), noPlatform("QT_QPA_PLATFORM", nullptr);
    const auto r = test::runCli(RELUME_STUDIO, {});
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_NE(r.err.find("there is no display to open a window on"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("relume render"), std::string::npos) << r.err;
    const auto help = test::runCli(RELUME_STUDIO, {"--help"});
    EXPECT_EQ(help.exitCode, 0) << help.err;
    EXPECT_NE(help.out.find("--screenshot"), std::string::npos) << help.out;
    const auto version = test::runCli(RELUME_STUDIO, {"--version"});
    EXPECT_EQ(version.exitCode, 0) << version.err;
    EXPECT_NE(version.out.find("Relume Studio 0."), std::string::npos) << version.out;
    EXPECT_NE(version.out.find("(commit "), std::string::npos) << version.out;
    // A display that is named but cannot be reached.
    const test::ScopedEnv gone("DISPLAY", ":97");
    const auto unreachable = test::runCli(RELUME_STUDIO, {});
    EXPECT_EQ(unreachable.exitCode, 2) << unreachable.err;
    EXPECT_NE(unreachable.err.find("the display cannot be opened (DISPLAY=:97"), std::string::npos) << unreachable.err;
}

TEST(StudioViewport, DrawsEveryDisplayModeAndKeepsAScreenshotOfEach) {
    test::TempDir dir("relume-studio-modes");
    const fs::path project = cliProject(dir);
    std::vector<QImage> frames;
    for (DisplayMode m : studio::kDisplayModes) {
        const fs::path shot = test::artefactFolder() / (std::string("viewport_mode_") + studio::modeName(m) + ".png");
        const auto r = test::runCli(RELUME_STUDIO, {project.string(), "--mode", studio::modeName(m), "--light", "0.3,0.4,0.87",
                                                    "--screenshot", shot.string()});
        ASSERT_EQ(r.exitCode, 0) << studio::modeName(m) << ": " << r.err;
        frames.emplace_back(QString::fromStdString(shot.string()));
        ASSERT_FALSE(frames.back().isNull());
    }
    // Each mode draws something of its own (no mode silently falls back to another).
    for (std::size_t i = 0; i < frames.size(); ++i)
        for (std::size_t k = i + 1; k < frames.size(); ++k)
            EXPECT_NE(frames[i], frames[k]) << studio::modeName(studio::kDisplayModes[i]) << " vs "
                                            << studio::modeName(studio::kDisplayModes[k]);
    // A mistake on the command line says what to give.
    const auto bad = test::runCli(RELUME_STUDIO, {project.string(), "--mode", "shiny", "--screenshot", (dir / "x.png").string()});
    EXPECT_EQ(bad.exitCode, 2);
    EXPECT_NE(bad.err.find("relit, coverage"), std::string::npos) << bad.err;
}

// ---- The studio as a user drives it ----

TEST(StudioApp, ScriptedCaptureFromNewProjectToExport) {
    const auto& a = test::demoAcquisition();
    test::TempDir dir("relume-studio-flow");
    MainWindow window;
    window.resize(1200, 800);
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));

    // New project: the wizard's three pages, filled in as a user would.
    studio::NewProjectWizard wizard(&window);
    wizard.folder->setText(QString::fromStdString((dir / "flow.relume").string()));
    wizard.mesh->setText(QString::fromStdString(a.mesh.string()));
    wizard.show();
    ASSERT_TRUE(wizard.validateCurrentPage());
    wizard.next();
    wizard.camera->setText(QString::fromStdString(a.camera.string()));
    ASSERT_TRUE(wizard.validateCurrentPage());
    wizard.next();
    wizard.accept();
    window.engine().create(wizard.request());
    auto done = test::waitIdle(window.engine());
    ASSERT_TRUE(done.ok) << done.message.toStdString();
    ASSERT_TRUE(window.engine().hasProject());
    const fs::path project = dir / "flow.relume";

    // Photos dropped on the window: the lights come from the chrome sphere, the model after each.
    std::vector<fs::path> photos(a.fitPhotos.begin(), a.fitPhotos.begin() + 10);
    dropFiles(window, photos);
    done = test::waitIdle(window.engine());
    ASSERT_TRUE(done.ok) << done.message.toStdString() << "\n" << window.notices()->toPlainText().toStdString();
    ASSERT_EQ(projectOf(window)->project.photos.size(), photos.size());
    auto model = window.engine().board()->model();
    ASSERT_TRUE(model);
    EXPECT_GT(model->fit.count(fit::VertexState::Fitted), model->fit.vertexCount() / 3);
    // The lights found on the sphere against the acquisition's true ones (its .lp).
    auto truth = io::readLp(a.lights);
    ASSERT_TRUE(truth) << truth.error().message;
    int lit = 0;
    for (const auto& p : projectOf(window)->project.photos) {
        if (!p.lightLp || p.lightStatus != model::LightStatus::Ok) continue;
        ++lit;
        const io::LpEntry* e = truth->find(p.originalName);
        ASSERT_TRUE(e) << p.originalName;
        EXPECT_LT(std::acos(std::clamp(p.lightLp->normalized().dot(e->light.normalized()), -1.0, 1.0)) * 180 / 3.14159265358979323846, 3.0)
            << p.originalName;
    }
    EXPECT_GE(lit, 8) << "lights found on the sphere";
    ASSERT_TRUE(test::waitFor([&] { return window.photos()->count() == static_cast<int>(photos.size()); }));

    // The light dial dragged: the render light follows, the viewport draws a new frame.
    auto* dial = window.lightPanel()->dial();
    const QImage before = grab(*window.viewport());
    const QPoint from = dial->toWidget(Eigen::Vector3d(0, 0, 1)).toPoint();
    const QPoint to = dial->toWidget(Eigen::Vector3d(0.6, 0.3, 0.74).normalized()).toPoint();
    QTest::mousePress(dial, Qt::LeftButton, {}, from);
    QMouseEvent move(QEvent::MouseMove, QPointF(to), dial->mapToGlobal(QPointF(to)), Qt::NoButton, Qt::LeftButton, Qt::NoModifier);
    QApplication::sendEvent(dial, &move);
    QTest::mouseRelease(dial, Qt::LeftButton, {}, to);
    EXPECT_GT(dial->renderLight().x(), 0.4);
    const QImage after = grab(*window.viewport());
    EXPECT_NE(before, after) << "the relit frame did not change with the light";
    EXPECT_EQ(window.viewport()->renderer(), "gpu");

    // Every display mode, from the mode box; a screenshot of each kept.
    std::vector<QImage> frames;
    for (DisplayMode m : studio::kDisplayModes) {
        window.modeBox()->setCurrentIndex(window.modeBox()->findData(static_cast<int>(m)));
        test::waitIdle(window.engine());  // coverage and error need the worker first
        frames.push_back(grab(*window.viewport()));
        frames.back().save(QString::fromStdString((test::artefactFolder() / (std::string("studio_mode_") + studio::modeName(m) + ".png")).string()));
        EXPECT_EQ(window.viewport()->mode(), m);
    }
    EXPECT_NE(frames[0], frames[5]) << "relit vs normals";
    window.setMode(DisplayMode::Relit);
    test::waitIdle(window.engine());
    window.grab().save(QString::fromStdString((test::artefactFolder() / "studio_window.png").string()));
    window.setMode(DisplayMode::Relit);

    // A photo's role changed from its context menu, undone and redone.
    const int photo = projectOf(window)->project.photos[2].id;
    auto menu = window.photos()->contextMenu({photo});
    auto* control = menu->findChild<QAction*>("control");
    ASSERT_TRUE(control);
    control->trigger();
    EXPECT_FALSE(window.undo()->undoAction()->isEnabled()) << "undo is disabled while a command runs";
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_EQ(projectOf(window)->project.findPhoto(photo)->role, model::PhotoRole::Control);
    ASSERT_TRUE(window.undo()->undoAction()->isEnabled())
        << "stack " << window.undo()->stack()->count() << " index " << window.undo()->stack()->index() << " busy "
        << window.engine().busy() << " writable " << window.engine().writable() << " done "
        << window.engine().history().done.size();
    window.undo()->undoAction()->trigger();
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_EQ(projectOf(window)->project.findPhoto(photo)->role, model::PhotoRole::Fit);
    ASSERT_TRUE(window.undo()->redoAction()->isEnabled());
    window.undo()->redoAction()->trigger();
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_EQ(projectOf(window)->project.findPhoto(photo)->role, model::PhotoRole::Control);
    EXPECT_EQ(window.undo()->stack()->count(), window.undo()->stack()->index());  // nothing left to redo

    // Validation with the control photo, then export.
    window.engine().validate();
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_EQ(window.validationTable()->rowCount(), 1);
    window.exportTo(QString::fromStdString((dir / "model.ply").string()));
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    window.exportTo(QString::fromStdString((dir / "model.glb").string()));
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_GT(fs::file_size(dir / "model.ply"), model->fit.vertexCount() * 12 * sizeof(float));
    EXPECT_GT(fs::file_size(dir / "model.glb"), model->fit.vertexCount() * 12 * sizeof(float));
    // The CLI sees the same project: every change was committed as it happened.
    const auto info = test::relumeJson({"info", project.string(), "--json"});
    EXPECT_EQ(info["photos"].size(), photos.size());
}

TEST(StudioApp, CancelDuringAFitLeavesTheProjectAsItWas) {
    test::TempDir dir("relume-studio-cancel");
    const fs::path project = cliProject(dir, 16);
    fs::remove_all(project / "cache");  // every photo projected again: a fit long enough to cancel
    MainWindow window;
    window.show();
    window.openProject(QString::fromStdString(project.string()));
    // The open fits too; cancel it at its first progress report, as the Cancel button does.
    const auto cancelAtFirstProgress = QObject::connect(&window.engine(), &studio::Engine::progress, &window.engine(),
                                                        [&] { window.engine().cancel(); }, Qt::DirectConnection);
    const std::string before = test::projectState(project);
    auto done = test::waitIdle(window.engine());
    QObject::disconnect(cancelAtFirstProgress);
    EXPECT_FALSE(done.ok);
    EXPECT_NE(done.message.indexOf("cancelled"), -1) << done.message.toStdString();
    EXPECT_FALSE(window.engine().board()->model()) << "a cancelled fit publishes no model";
    EXPECT_EQ(test::projectState(project), before);

    // A fit started by the user and cancelled with the button.
    bool clicked = false;
    const auto clickAtProgress = QObject::connect(&window.engine(), &studio::Engine::progress, &window, [&] {
        if (!clicked && window.cancelButton()->isEnabled()) {
            clicked = true;
            QTest::mouseClick(window.cancelButton(), Qt::LeftButton);
        }
    });
    window.engine().fit();
    done = test::waitIdle(window.engine());
    QObject::disconnect(clickAtProgress);
    ASSERT_TRUE(clicked);
    EXPECT_FALSE(done.ok) << "the fit ended before the click reached it";
    EXPECT_EQ(test::projectState(project), before);
    // And then it fits when left alone.
    window.engine().fit();
    EXPECT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_TRUE(window.engine().board()->model());
}

TEST(StudioApp, TheEventLoopNeverStallsOverAHundredMillisecondsDuringAFit) {
    test::TempDir dir("relume-studio-stall");
    const fs::path project = cliProject(dir, 16);
    fs::remove_all(project / "cache");  // the open's fit projects every photo again
    MainWindow window;
    window.show();
    ASSERT_TRUE(QTest::qWaitForWindowExposed(&window));
    // The GUI thread's longest gap between two ticks of a 5 ms timer, from the open until its
    // model arrives (loading, projection, fit; the redraw that follows is the viewport's frame
    // time, measured apart). The time the thread waited for a core while other tests ran beside
    // it is taken out: it was ready to answer, and a timed test must not fail on a loaded machine.
    // Time it spent working or blocked (on a lock the engine holds, say) still counts.
    QElapsedTimer clock;
    qint64 last = 0, longest = 0, longestWall = 0;
    double lastWait = runQueueWaitMs();
    QTimer tick;
    tick.setInterval(5);
    QObject::connect(&tick, &QTimer::timeout, [&] {
        const qint64 now = clock.elapsed();
        const double wait = runQueueWaitMs();
        longestWall = std::max(longestWall, now - last);
        longest = std::max(longest, now - last - static_cast<qint64>(wait - lastWait));
        last = now;
        lastWait = wait;
    });
    bool refitted = false;
    QObject::connect(&window.engine(), &studio::Engine::modelChanged, &window, [&] { refitted = true; tick.stop(); });
    clock.start();
    tick.start();
    window.openProject(QString::fromStdString(project.string()));
    ASSERT_TRUE(test::waitFor([&] { return refitted; }, 120));
    test::waitIdle(window.engine());
    std::printf("longest event-loop stall during the fit: %lld ms (%lld ms with waits for a core) over %lld ms\n",
                static_cast<long long>(longest), static_cast<long long>(longestWall), static_cast<long long>(last));
    EXPECT_GT(last, 100) << "the fit was too short to say anything";
    EXPECT_LE(longest, 100);
}

TEST(StudioApp, KillNineWhilePhotosArriveKeepsEveryCommittedPhotoAndAModel) {
    const auto& a = test::demoAcquisition();
    test::TempDir dir("relume-studio-kill");
    const fs::path project = dir / "kill.relume";
    ASSERT_EQ(test::runRelume({"new", project.string(), "--mesh", a.mesh.string()}).exitCode, 0);
    ASSERT_EQ(test::runRelume({"add-view", project.string(), "--camera", a.camera.string()}).exitCode, 0);
    QStringList args = {QString::fromStdString(project.string()), "--lp", QString::fromStdString(a.lights.string())};
    for (const auto& p : a.fitPhotos) args << "--add" << QString::fromStdString(p.string());
    QProcess studio;
    QProcessEnvironment env = QProcessEnvironment::systemEnvironment();
    env.insert("XDG_CONFIG_HOME", QString::fromStdString((dir / "config").string()));  // not the user's settings
    studio.setProcessEnvironment(env);
    studio.start(RELUME_STUDIO, args);
    ASSERT_TRUE(studio.waitForStarted());
    // Killed once a few photos are committed (each photo is its own journal entry), mid-stream.
    const auto committed = [&] {
        auto journal = io::readJournal(project);
        int n = 0;
        if (journal)
            for (const auto& e : *journal) n += e.command == "photo add";
        return n;
    };
    ASSERT_TRUE(test::waitFor([&] { return committed() >= 4; }, 120)) << studio.readAllStandardError().toStdString();
    ::kill(static_cast<pid_t>(studio.processId()), SIGKILL);
    studio.waitForFinished();
    const int photos = committed();
    EXPECT_LT(photos, static_cast<int>(a.fitPhotos.size())) << "killed too late to test anything";

    // Reopened: every committed photo is there, with its file, and the model fits; the takeover is said.
    std::vector<std::string> notices;
    pipeline::OpenOptions options;
    options.events = [&](const pipeline::Event& e) {
        if (const auto* n = std::get_if<pipeline::Notice>(&e)) notices.push_back(n->text);
    };
    {
        auto s = pipeline::Session::open(project, options);
        ASSERT_TRUE(s) << s.error().message;
        ASSERT_EQ(static_cast<int>(s->project().photos.size()), photos);
        for (const auto& p : s->project().photos) EXPECT_TRUE(fs::exists(s->photoPath(p))) << p.file;
        auto fitted = s->fit();
        ASSERT_TRUE(fitted) << fitted.error().message;
        EXPECT_GT(fitted->count(fit::VertexState::Fitted), 0u);
    }
    ASSERT_FALSE(notices.empty());
    EXPECT_NE(notices.front().find("ended without finishing"), std::string::npos) << notices.front();
    // And the studio draws it.
    const auto shot = test::runCli(RELUME_STUDIO, {project.string(), "--screenshot", (dir / "after.png").string()});
    EXPECT_EQ(shot.exitCode, 0) << shot.err;
}

// ---- Bad input: a clear message, nothing lost ----

TEST(StudioBadInput, AFolderThatIsNotAProjectIsRefusedAndLeftAlone) {
    test::TempDir dir("relume-studio-bad");
    fs::create_directories(dir / "holiday");
    test::writeText(dir / "holiday/notes.txt", "x");
    MainWindow window;
    window.openProject(QString::fromStdString((dir / "holiday").string()));
    test::waitIdle(window.engine());
    EXPECT_NE(window.notices()->toPlainText().indexOf("is not a Relume project"), -1);
    EXPECT_FALSE(fs::exists(dir / "holiday/project.json"));
    EXPECT_FALSE(fs::exists(dir / "holiday/project.lock"));
    EXPECT_FALSE(window.engine().hasProject());
}

TEST(StudioBadInput, APhotoOfAnotherSizeIsRefusedNamingItAndTheProjectIsUnchanged) {
    test::TempDir dir("relume-studio-size");
    const fs::path project = cliProject(dir, 4);
    QImage wrong(100, 80, QImage::Format_RGB888);
    wrong.fill(Qt::gray);
    const fs::path file = dir / "small.png";
    ASSERT_TRUE(wrong.save(QString::fromStdString(file.string())));
    MainWindow window;
    window.openProject(QString::fromStdString(project.string()));
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    const std::string before = test::projectState(project);
    dropFiles(window, {file});
    const auto done = test::waitIdle(window.engine());
    EXPECT_FALSE(done.ok);
    EXPECT_NE(done.message.indexOf("small.png"), -1) << done.message.toStdString();
    EXPECT_NE(window.notices()->toPlainText().indexOf("small.png"), -1);
    EXPECT_EQ(test::projectState(project), before);
}

TEST(StudioBadInput, AFailingCommandNamesThePhotoAndANewerProjectOpensReadOnly) {
    test::TempDir dir("relume-studio-fail");
    const fs::path project = cliProject(dir, 4);
    MainWindow window;
    window.openProject(QString::fromStdString(project.string()));
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    const std::string before = test::projectState(project);
    window.engine().removePhotos({999});
    const auto done = test::waitIdle(window.engine());
    EXPECT_FALSE(done.ok);
    EXPECT_NE(done.message.indexOf("999"), -1) << done.message.toStdString();
    EXPECT_EQ(test::projectState(project), before);
    // A newer project schema: refused with the reason, the file untouched.
    std::string manifest = test::readText(project / "project.json");
    const auto at = manifest.find("\"schema\"");
    ASSERT_NE(at, std::string::npos);
    manifest.replace(at, manifest.find(',', at) - at, "\"schema\": 999");
    window.engine().close();
    test::waitIdle(window.engine());
    test::writeText(project / "project.json", manifest);
    window.openProject(QString::fromStdString(project.string()));
    test::waitIdle(window.engine());
    // Opened read-only, saying so; an edit is refused; nothing is written.
    ASSERT_TRUE(window.engine().hasProject());
    EXPECT_FALSE(window.engine().writable());
    EXPECT_NE(window.notices()->toPlainText().indexOf("newer Relume"), -1) << window.notices()->toPlainText().toStdString();
    EXPECT_NE(window.windowTitle().indexOf("read-only"), -1);
    EXPECT_FALSE(window.undo()->undoAction()->isEnabled());
    window.engine().setRole({projectOf(window)->project.photos.front().id}, model::PhotoRole::Skipped);
    const auto refused = test::waitIdle(window.engine());
    EXPECT_FALSE(refused.ok);
    EXPECT_NE(refused.message.indexOf("read"), -1) << refused.message.toStdString();
    EXPECT_EQ(test::readText(project / "project.json"), manifest);
}

TEST(StudioBadInput, AProjectWhoseMeshAndPhotosWereMovedOffersToLocateThemAndCopiesThemBack) {
    test::TempDir dir("relume-studio-moved");
    const fs::path project = cliProject(dir, 4);
    fs::create_directories(dir / "moved");
    fs::rename(project / "photos", dir / "moved/photos");
    fs::rename(project / "mesh", dir / "moved/mesh");
    const std::string manifest = test::readText(project / "project.json");
    MainWindow window;
    window.show();
    QStringList missing;
    bool meshMissing = false;
    QObject::connect(&window.engine(), &studio::Engine::missingFiles, &window,
                     [&](const QString&, const QStringList& files, bool mesh) { missing = files; meshMissing = mesh; });
    window.openProject(QString::fromStdString(project.string()));
    const auto opened = test::waitIdle(window.engine());
    EXPECT_FALSE(opened.ok) << "a project without its mesh cannot open";
    EXPECT_TRUE(meshMissing);
    EXPECT_EQ(missing.size(), 1 + 4 + 3);  // the mesh, the fit photos and the control photos
    EXPECT_TRUE(window.findChild<QWidget*>("locateFiles")) << "the dialog offering to locate them";
    EXPECT_NE(window.notices()->toPlainText().indexOf("is missing its mesh"), -1);
    EXPECT_EQ(test::readText(project / "project.json"), manifest);
    // Pointed at the folder they went to: copied back, the project opens and fits.
    window.engine().restoreMissingFiles(QString::fromStdString(project.string()),
                                        QString::fromStdString((dir / "moved").string()));
    const auto restored = test::waitIdle(window.engine());
    ASSERT_TRUE(restored.ok) << restored.message.toStdString();
    EXPECT_TRUE(window.engine().hasProject());
    EXPECT_TRUE(window.engine().board()->model());
    EXPECT_NE(window.notices()->toPlainText().indexOf("restored 8 file(s)"), -1) << window.notices()->toPlainText().toStdString();
    EXPECT_EQ(projectOf(window)->project.photos.size(), 7u);
    for (const auto& p : projectOf(window)->project.photos) EXPECT_EQ(p.status != model::PhotoStatus::Failed, true) << p.file;
}

TEST(StudioApp, TheEngineComputesOnTheGpuWhenAskedAndFitsAsTheCpuDoes) {
    test::TempDir dir("relume-studio-device");
    const fs::path project = cliProject(dir, 8);
    std::size_t cpuFitted = 0;
    {
        MainWindow window;
        window.openProject(QString::fromStdString(project.string()));
        ASSERT_TRUE(test::waitIdle(window.engine()).ok);
        cpuFitted = window.engine().board()->model()->fit.count(fit::VertexState::Fitted);
    }
    fs::remove_all(project / "cache");
    MainWindow window;
    window.engine().setComputeOnGpu(true);
    window.openProject(QString::fromStdString(project.string()));
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_NE(window.notices()->toPlainText().indexOf("computing on the GPU"), -1) << window.notices()->toPlainText().toStdString();
    ASSERT_TRUE(window.engine().board()->model());
    const std::size_t gpuFitted = window.engine().board()->model()->fit.count(fit::VertexState::Fitted);
    EXPECT_GT(gpuFitted, 0u);
    EXPECT_NEAR(double(gpuFitted), double(cpuFitted), 0.01 * cpuFitted);
    // Back to the CPU: the project is opened again and fits.
    window.engine().setComputeOnGpu(false);
    ASSERT_TRUE(test::waitIdle(window.engine()).ok);
    EXPECT_TRUE(window.engine().board()->model());
}

TEST(StudioApp, RecentProjectsAndLayoutAreRemembered) {
    test::TempDir dir("relume-studio-settings");
    const fs::path project = cliProject(dir, 2);
    {
        MainWindow window;
        window.openProject(QString::fromStdString(project.string()));
        ASSERT_TRUE(test::waitIdle(window.engine()).ok);
        window.close();
    }
    const QStringList recent = QSettings().value("recent").toStringList();
    ASSERT_FALSE(recent.isEmpty());
    EXPECT_EQ(recent.front().toStdString(), project.string());
    EXPECT_FALSE(QSettings().value("window/state").toByteArray().isEmpty());
}

}  // namespace
}  // namespace relume

int main(int argc, char** argv) {
    relume::studio::prepareApplication();
    QApplication app(argc, argv);
    // The tests' settings apart from the user's, and from the other test processes ctest runs at
    // the same time: a folder of this process's own.
    QApplication::setOrganizationName("Relume-tests");
    QApplication::setApplicationName("Relume Studio tests");
    static relume::test::TempDir settings("relume-studio-settings");
    QSettings::setPath(QSettings::NativeFormat, QSettings::UserScope, QString::fromStdString(settings.path().string()));
    QSettings().clear();
    relume::studio::initResources();
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
