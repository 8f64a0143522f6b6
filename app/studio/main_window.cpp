#include "main_window.h"

#include "capture_controller.h"

#include <QAction>
#include <QApplication>
#include <QCloseEvent>
#include <QComboBox>
#include <QDialogButtonBox>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFutureWatcher>
#include <QtConcurrent/QtConcurrentRun>
#include <QFormLayout>
#include <QHeaderView>
#include <QLabel>
#include <QMenuBar>
#include <QMessageBox>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QPointer>
#include <QProgressBar>
#include <QPushButton>
#include <QSettings>
#include <QSlider>
#include <QStatusBar>
#include <QTableWidget>
#include <QTimer>
#include <QToolBar>
#include <QUndoView>
#include <QVBoxLayout>
#include <cstdio>
#include <utility>
#include <opencv2/imgproc.hpp>

#include "help.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "base/log.h"
#include "model/light.h"
#include "new_project_wizard.h"
#include "panels/calibration_panel.h"
#include "panels/light_dial.h"
#include "panels/photo_status.h"
#include "panels/photos_panel.h"
#include "undo_adapter.h"
#include "viewport/viewport.h"

namespace relume::studio {
namespace {

constexpr int kRecentMax = 8;
constexpr int kOverlayMaxSide = 2048;  // the photo over the render needs no more

QImage photoImage(const std::filesystem::path& path) {
    auto image = io::loadLinearImage(path);
    if (!image) return {};
    cv::Mat rgb = image->rgb;
    const int longest = std::max(rgb.cols, rgb.rows);
    if (longest > kOverlayMaxSide) cv::resize(rgb, rgb, {}, double(kOverlayMaxSide) / longest, double(kOverlayMaxSide) / longest, cv::INTER_AREA);
    const cv::Mat srgb = io::toSrgb8(rgb);
    QImage out(srgb.cols, srgb.rows, QImage::Format_RGB888);
    for (int y = 0; y < srgb.rows; ++y) std::memcpy(out.scanLine(y), srgb.ptr(y), static_cast<std::size_t>(srgb.cols) * 3);
    return out;
}

bool isProjectFolder(const QString& path) { return QFileInfo(path + "/project.json").isFile(); }

// Decodes a photo on the thread pool (a DSLR's JPEG takes a few hundred ms, the GUI thread must not
// wait for it) and hands it to `then` on the GUI thread, unless `receiver` is gone by then.
void loadPhotoAsync(QObject* receiver, const std::filesystem::path& path, std::function<void(const QImage&)> then) {
    auto* watcher = new QFutureWatcher<QImage>(receiver);
    QObject::connect(watcher, &QFutureWatcher<QImage>::finished, receiver, [watcher, then = std::move(then)] {
        then(watcher->result());
        watcher->deleteLater();
    });
    watcher->setFuture(QtConcurrent::run(photoImage, path));
}

}  // namespace

MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent), m_engine(new Engine(this)) {
    setWindowTitle("Relume Studio");
    setObjectName("mainWindow");
    setAcceptDrops(true);
    m_undo = new UndoAdapter(*m_engine, this);
    m_viewport = new Viewport(this);
    m_viewport->setObjectName("viewport");
    setCentralWidget(m_viewport);
    buildDocks();
    buildToolbar();
    buildMenus();

    m_stage = new QLabel("No project open: File ▸ New project, or File ▸ Open", this);
    m_progress = new QProgressBar(this);
    m_progress->setRange(0, 1000);
    m_progress->setMaximumWidth(220);
    m_progress->setVisible(false);
    m_cancel = new QPushButton("Cancel", this);
    m_cancel->setObjectName("cancel");
    m_cancel->setEnabled(false);
    m_frameLabel = new QLabel(this);
    statusBar()->addWidget(m_stage, 1);
    statusBar()->addPermanentWidget(m_frameLabel);
    statusBar()->addPermanentWidget(m_progress);
    statusBar()->addPermanentWidget(m_cancel);

    connect(m_cancel, &QPushButton::clicked, m_engine, &Engine::cancel);
    connect(m_engine, &Engine::busyChanged, this, [this](bool busy) {
        m_cancel->setEnabled(busy);
        m_progress->setVisible(busy);
        if (!busy) m_stage->setText(m_engine->hasProject() ? "Ready" : "No project open");
    });
    connect(m_engine, &Engine::progress, this, [this](const QString& stage, double fraction, bool) {
        m_stage->setText(stage);
        m_progress->setValue(static_cast<int>(fraction * 1000));
    });
    connect(m_engine, &Engine::notice, this, &MainWindow::addNotice);
    connect(m_viewport, &Viewport::notice, this, &MainWindow::addNotice);
    connect(m_engine, &Engine::finished, this, &MainWindow::onFinished);
    connect(m_engine, &Engine::sessionEvent, this, &MainWindow::onSessionEvent);
    connect(m_engine, &Engine::projectChanged, this, &MainWindow::refreshProject);
    connect(m_engine, &Engine::modelChanged, this, &MainWindow::refreshModel);
    connect(m_engine, &Engine::opened, this, [this](const QString& folder, bool writable) {
        setWindowTitle(QFileInfo(folder).fileName() + (writable ? "" : " (read-only)") + " — Relume Studio");
        rememberRecent(folder);
        for (auto* a : m_needProject) a->setEnabled(true);
        for (auto* a : m_needWritable) a->setEnabled(writable);
        m_photos->setEditable(writable);
        m_viewport->setMesh(m_engine->mesh());
        refreshViewChoice();
        snapToCurrentView();
    });
    connect(m_engine, &Engine::closed, this, [this] {
        for (auto* a : m_needProject) a->setEnabled(false);
        setWindowTitle("Relume Studio");
        m_viewport->setModel(nullptr);
        m_viewport->setMesh(nullptr);
        m_viewport->setErrorMap({});
        m_photos->clear();
        m_validation->setRowCount(0);
        m_errorMap->clear();
        m_light->dial()->setMeasured({});
        m_light->dial()->setSuggested({});
        m_light->dial()->setCandidates({});
        m_calibration->editor()->clear();
        m_calibrationPhoto = -1;
        m_calibrationImage = {};
        const QSignalBlocker block(m_viewBox);
        m_viewBox->clear();
    });
    connect(m_engine, &Engine::suggestions, this, [this](int view, const QVector<SuggestedLight>& lights) {
        if (view == currentView()) m_light->dial()->setSuggested(lights);
    });
    connect(m_engine, &Engine::gapsReady, this, [this](std::shared_ptr<const VertexGaps> gaps) {
        if (gaps->view == currentView()) m_viewport->setGaps(gaps->gapDeg);
    });
    connect(m_engine, &Engine::validationReady, this, [this](const QVector<ControlFigure>& photos, double mean) {
        m_validation->setRowCount(static_cast<int>(photos.size()));
        for (int r = 0; r < photos.size(); ++r) {
            const auto& c = photos[r];
            const QStringList cells = {QString::number(c.photo), QFileInfo(c.file).fileName(),
                                       QString::number(c.psnrSrgb, 'f', 2), QString::number(c.psnrLinear, 'f', 2)};
            for (int k = 0; k < cells.size(); ++k) {
                auto* item = new QTableWidgetItem(cells[k]);
                item->setData(Qt::UserRole, c.errorMap);
                m_validation->setItem(r, k, item);
            }
        }
        addNotice(0, QString("validation: mean PSNR %1 dB (sRGB) over %2 control photos").arg(mean, 0, 'f', 2).arg(photos.size()));
        // The viewport's error mode shows the map of the current view's first control photo.
        auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
        for (int r = 0; p && r < photos.size(); ++r)
            if (const auto* photo = p->project.findPhoto(photos[r].photo); photo && photo->view == currentView()) {
                m_validation->selectRow(r);
                m_viewport->setErrorMap(QImage(photos[r].errorMap));
                break;
            }
    });
    connect(m_engine, &Engine::exported, this, [this](const QString& path) { addNotice(0, "exported " + path); });
    connect(m_engine, &Engine::missingFiles, this, &MainWindow::offerToLocate);
    connect(m_viewport, &Viewport::frameDrawn, this, [this](double ms) {
        m_frameLabel->setText(QString("%1 ms/frame (%2)").arg(ms, 0, 'f', 1).arg(m_viewport->renderer()));
    });

    // The engine's log (GL debug output, the rasteriser's fallback) to the notices, from any thread.
    QPointer<MainWindow> self(this);
    log::setSink([self](log::Level level, const std::string& text) {
        if (level < log::Level::Warning) return;
        QMetaObject::invokeMethod(qApp, [self, level, line = QString::fromStdString(text)] {
            if (self) self->addNotice(level == log::Level::Error ? 2 : 1, "log: " + line);
        }, Qt::QueuedConnection);
    });

    QSettings settings;
    restoreGeometry(settings.value("window/geometry").toByteArray());
    restoreState(settings.value("window/state").toByteArray());
    m_viewport->setCpuOnly(settings.value("device/viewport", "gpu").toString() == "cpu");
    m_engine->setComputeOnGpu(settings.value("device/compute", "cpu").toString() == "gpu");
    for (auto* a : m_needProject) a->setEnabled(false);
}

MainWindow::~MainWindow() {
    // The camera thread first: it hands its last events to the engine, which goes before it.
    m_capture->disconnectCamera();
    // Back to stderr, as the log starts out.
    log::setSink([](log::Level level, const std::string& text) {
        if (level >= log::Level::Warning) std::fprintf(stderr, "%s\n", text.c_str());
    });
}

int MainWindow::currentView() const { return std::max(0, m_viewBox->currentIndex()); }

void MainWindow::buildDocks() {
    const auto dock = [this](const QString& title, const QString& name, QWidget* body, Qt::DockWidgetArea area) {
        auto* d = new QDockWidget(title, this);
        d->setObjectName(name);
        d->setWidget(body);
        addDockWidget(area, d);
        return d;
    };
    m_photos = new PhotosPanel(this);
    m_photos->setObjectName("photos");
    dock("Photos", "photosDock", m_photos, Qt::LeftDockWidgetArea);
    m_light = new LightPanel(this);
    m_light->setObjectName("lightPanel");
    dock("Light", "lightDock", m_light, Qt::RightDockWidgetArea);
    m_calibration = new CalibrationPanel(this);
    dock("Calibration", "calibrationDock", m_calibration, Qt::RightDockWidgetArea);

    auto* validation = new QWidget(this);
    m_validation = new QTableWidget(0, 4, validation);
    m_validation->setObjectName("validation");
    m_validation->setHorizontalHeaderLabels({"Photo", "File", "PSNR sRGB (dB)", "PSNR linear (dB)"});
    m_validation->horizontalHeader()->setStretchLastSection(true);
    m_validation->setSelectionBehavior(QAbstractItemView::SelectRows);
    m_validation->setEditTriggers(QAbstractItemView::NoEditTriggers);
    m_errorMap = new QLabel("Run Validate to compare the model with the control photos", validation);
    m_errorMap->setMinimumHeight(120);
    m_errorMap->setAlignment(Qt::AlignCenter);
    auto* vl = new QVBoxLayout(validation);
    vl->addWidget(m_validation, 1);
    vl->addWidget(m_errorMap, 1);
    connect(m_validation, &QTableWidget::itemSelectionChanged, this, [this] {
        const auto items = m_validation->selectedItems();
        if (items.isEmpty()) return;
        const QImage map(items.front()->data(Qt::UserRole).toString());
        m_errorMap->setPixmap(QPixmap::fromImage(map.scaled(m_errorMap->size(), Qt::KeepAspectRatio, Qt::SmoothTransformation)));
        m_viewport->setErrorMap(map);
    });
    auto* validationDock = dock("Validation", "validationDock", validation, Qt::BottomDockWidgetArea);

    m_notices = new QPlainTextEdit(this);
    m_notices->setObjectName("notices");
    m_notices->setReadOnly(true);
    m_notices->setMaximumBlockCount(5000);
    auto* noticesDock = dock("Notices", "noticesDock", m_notices, Qt::BottomDockWidgetArea);
    auto* history = new QUndoView(m_undo->stack(), this);
    history->setEmptyLabel("(project created)");
    m_undo->guardView(history);  // a click in it undoes too: not while a command runs
    auto* historyDock = dock("History", "historyDock", history, Qt::BottomDockWidgetArea);
    tabifyDockWidget(noticesDock, validationDock);
    tabifyDockWidget(noticesDock, historyDock);
    noticesDock->raise();
    buildCaptureDock();

    connect(m_photos, &PhotosPanel::roleRequested, m_engine, &Engine::setRole);
    connect(m_photos, &PhotosPanel::removeRequested, m_engine, &Engine::removePhotos);
    connect(m_photos, &PhotosPanel::redetectRequested, m_engine, &Engine::redetectLight);
    connect(m_photos, &PhotosPanel::setLightRequested, this, &MainWindow::setLightDialog);
    connect(m_photos, &QListWidget::itemSelectionChanged, this, &MainWindow::refreshCalibration);
    connect(m_light, &LightPanel::renderLightChanged, this, [this](const Eigen::Vector3d& l) {
        if (auto p = m_engine->board() ? m_engine->board()->project() : nullptr; p && !p->project.views.empty())
            m_viewport->setLight(l, p->project.views[static_cast<std::size_t>(currentView())].camera);
    });
    // The calibration dock works on the view of the photo it shows.
    connect(m_light->dial(), &LightDial::dragging, m_viewport, &Viewport::setInteracting);
    connect(m_calibration, &CalibrationPanel::findSpheresRequested, this,
            [this] { m_engine->findSpheres(calibrationView(), m_calibrationPhoto); });
    connect(m_calibration, &CalibrationPanel::alignRequested, this,
            [this] { m_engine->alignView(calibrationView(), m_calibrationPhoto); });
    connect(m_calibration->editor(), &SphereEditor::spheresEdited, this,
            [this](const std::vector<model::SphereOutline>& s) { m_engine->setSpheres(calibrationView(), s); });
}

void MainWindow::buildToolbar() {
    auto* bar = addToolBar("Main");
    bar->setObjectName("mainToolbar");
    m_viewBox = new QComboBox(this);
    m_viewBox->setObjectName("viewBox");
    m_viewBox->setToolTip("The view whose camera the viewport and the light dial use");
    bar->addWidget(new QLabel(" View ", this));
    bar->addWidget(m_viewBox);
    connect(m_viewBox, &QComboBox::currentIndexChanged, this, [this] {
        m_light->dial()->setSuggested({});  // they were in the other view's frame
        snapToCurrentView();
        refreshProject();
        if (m_engine->board() && m_engine->board()->model()) requestSuggestion();
    });
    m_modeBox = new QComboBox(this);
    m_modeBox->setObjectName("modeBox");
    for (DisplayMode m : kDisplayModes) m_modeBox->addItem(modeTitle(m), static_cast<int>(m));
    bar->addWidget(new QLabel(" Show ", this));
    bar->addWidget(m_modeBox);
    connect(m_modeBox, &QComboBox::currentIndexChanged, this,
            [this](int i) { setMode(static_cast<DisplayMode>(m_modeBox->itemData(i).toInt())); });
    m_opacity = new QSlider(Qt::Horizontal, this);
    m_opacity->setObjectName("photoOpacity");
    m_opacity->setRange(0, 100);
    m_opacity->setMaximumWidth(140);
    m_opacity->setToolTip("The view's photo over the render (0: render only), to judge the alignment");
    bar->addWidget(new QLabel(" Photo ", this));
    bar->addWidget(m_opacity);
    connect(m_opacity, &QSlider::valueChanged, this, [this](int v) { m_viewport->setPhotoOpacity(v / 100.0); });
}

void MainWindow::buildMenus() {
    const auto action = [this](QMenu* menu, const QString& text, const QKeySequence& key, auto slot, bool needsProject) {
        QAction* a = menu->addAction(text, this, slot);
        if (!key.isEmpty()) a->setShortcut(key);
        if (needsProject) m_needProject.append(a);
        return a;
    };
    QMenu* file = menuBar()->addMenu("&File");
    action(file, "&New project…", QKeySequence::New, [this] { newProjectDialog(); }, false);
    action(file, "&Open project…", QKeySequence::Open, [this] { openDialog(); }, false);
    m_recentMenu = file->addMenu("Open &recent");
    rebuildRecentMenu();
    action(file, "Import &RTI folder…", QKeySequence("Ctrl+Shift+R"), [this] { importRtiDialog(); }, false);
    file->addSeparator();
    m_needWritable << action(file, "&Add photos…", QKeySequence("Ctrl+Shift+A"), [this] { addPhotosDialog(); }, true);
    m_needWritable << action(file, "Import &lights (.lp)…", QKeySequence(), [this] { importLightsDialog(); }, true);
    m_needWritable << action(file, "Import &camera…", QKeySequence(), [this] { importCameraDialog(); }, true);
    file->addSeparator();
    action(file, "Export &PLY…", QKeySequence("Ctrl+E"), [this] { exportDialog(false); }, true);
    action(file, "Export &glTF…", QKeySequence("Ctrl+Shift+E"), [this] { exportDialog(true); }, true);
    file->addSeparator();
    action(file, "&Close project", QKeySequence::Close, [this] { m_engine->close(); }, true);
    action(file, "&Quit", QKeySequence::Quit, [this] { close(); }, false);

    QMenu* edit = menuBar()->addMenu("&Edit");
    edit->addAction(m_undo->undoAction());
    edit->addAction(m_undo->redoAction());

    QMenu* work = menuBar()->addMenu("&Model");
    action(work, "&Fit", QKeySequence("Ctrl+F"), [this] { m_engine->fit(); }, true);
    action(work, "&Suggest the next light", QKeySequence("Ctrl+L"), [this] { m_engine->suggest(currentView()); }, true);
    action(work, "Suggest among &candidate lights (.lp)…", QKeySequence(), [this] { suggestAmongCandidates(); }, true);
    action(work, "&Validate with the control photos", QKeySequence("Ctrl+Shift+V"), [this] { m_engine->validate(); }, true);
    action(work, "Cancel the running work", QKeySequence(Qt::Key_Escape), [this] { m_engine->cancel(); }, false);

    QMenu* view = menuBar()->addMenu("&View");
    action(view, "&Snap to the view's camera", QKeySequence("Ctrl+0"), [this] { snapToCurrentView(); }, true);
    for (std::size_t i = 0; i < kDisplayModes.size(); ++i) {
        const DisplayMode m = kDisplayModes[i];
        action(view, modeTitle(m), QKeySequence(QString("Ctrl+%1").arg(i + 1)), [this, m] { setMode(m); }, false);
    }
    view->addSeparator();
    QAction* gpuCompute = view->addAction("Compute on the &GPU");
    gpuCompute->setObjectName("computeOnGpu");
    gpuCompute->setCheckable(true);
    gpuCompute->setToolTip("Projection, moments and fit on the GPU (a headless context of the engine's); the project is opened again");
    gpuCompute->setChecked(QSettings().value("device/compute", "cpu").toString() == "gpu");
    connect(gpuCompute, &QAction::toggled, this, [this](bool on) {
        QSettings().setValue("device/compute", on ? "gpu" : "cpu");
        m_engine->setComputeOnGpu(on);
    });
    QAction* cpu = view->addAction("Draw with the &CPU renderer");
    cpu->setCheckable(true);
    cpu->setChecked(QSettings().value("device/viewport", "gpu").toString() == "cpu");
    connect(cpu, &QAction::toggled, this, [this](bool on) {
        QSettings().setValue("device/viewport", on ? "cpu" : "gpu");
        m_viewport->setCpuOnly(on);
    });
    for (auto* d : findChildren<QDockWidget*>()) view->addAction(d->toggleViewAction());

    QMenu* help = menuBar()->addMenu("&Help");
    help->addAction("&First capture guide", QKeySequence::HelpContents, this, [this] { showHelp(this, HelpPage::FirstCapture); });
    help->addAction("&Keyboard shortcuts", this, [this] { showHelp(this, HelpPage::Shortcuts); });
    help->addAction("&About Relume Studio", this, [this] { showHelp(this, HelpPage::About); });
}

void MainWindow::openProject(const QString& folder) {
    if (!isProjectFolder(folder)) {
        addNotice(2, folder + " is not a Relume project (it has no project.json): choose a project folder, or File ▸ "
                              "New project to make one");
        return;
    }
    m_engine->open(folder);
}

void MainWindow::openProject(const QString& folder, const StudioOptions& start) {
    openProject(folder);
    // Once open: the view, light and mode asked for, then the photos to add, one command each.
    auto once = std::make_shared<QMetaObject::Connection>();
    *once = connect(m_engine, &Engine::opened, this, [this, once, start] {
        disconnect(*once);
        auto p = m_engine->board()->project();
        int view = 0;
        if (!start.view.isEmpty()) {
            bool isIndex = false;
            const int index = start.view.toInt(&isIndex);
            view = -1;
            for (std::size_t i = 0; i < p->project.views.size(); ++i)
                if (QString::fromStdString(p->project.views[i].name) == start.view) view = static_cast<int>(i);
            if (view < 0 && isIndex && index >= 0 && index < static_cast<int>(p->project.views.size())) view = index;
            if (view < 0) {
                addNotice(2, "--view " + start.view + ": the project has no such view; showing the first");
                view = 0;
            }
            m_viewBox->setCurrentIndex(view);
        }
        if (start.light) {
            m_light->setRenderLight(*start.light);
            if (!p->project.views.empty())
                m_viewport->setLight(*start.light, p->project.views[static_cast<std::size_t>(currentView())].camera);
        }
        setMode(start.mode);
        for (const QString& photo : start.add)
            m_engine->addPhotos(currentView(), {QDir(photo).absolutePath()}, model::PhotoRole::Fit,
                                start.lp.isEmpty() ? QString() : QDir(start.lp).absolutePath());
    });
}

void MainWindow::addPhotoFiles(const QStringList& files) {
    if (!m_engine->hasProject()) {
        addNotice(2, "open or create a project before adding photos");
        return;
    }
    m_engine->addPhotos(currentView(), files);
}

void MainWindow::exportTo(const QString& path) {
    const bool gltf = path.endsWith(".gltf", Qt::CaseInsensitive) || path.endsWith(".glb", Qt::CaseInsensitive);
    m_engine->exportModel(path, gltf ? pipeline::ExportFormat::Gltf : pipeline::ExportFormat::Ply);
}

void MainWindow::setMode(DisplayMode mode) {
    const int index = m_modeBox->findData(static_cast<int>(mode));
    if (m_modeBox->currentIndex() != index) {
        m_modeBox->setCurrentIndex(index);  // comes back here through the signal
        return;
    }
    m_viewport->setMode(mode);
    if (!m_engine->hasProject()) return;
    if (mode == DisplayMode::CoverageGap) m_engine->computeGaps(currentView());
    if (mode == DisplayMode::ControlError) m_engine->validate();
}

std::filesystem::path MainWindow::viewPhotoPath(int view) const {
    auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
    if (!p) return {};
    for (const auto& photo : p->project.photos)
        if (photo.view == view) return m_engine->folder().toStdString() + "/" + photo.file;
    return {};
}

void MainWindow::snapToCurrentView() {
    auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
    if (!p || p->project.views.empty()) return;
    const int view = currentView();
    const auto& camera = p->project.views[static_cast<std::size_t>(view)].camera;
    m_viewport->setSettings({p->project.settings.ambient, p->project.settings.depthMapSize, true});
    m_viewport->snapToView(camera, {});
    m_viewport->setLight(m_light->dial()->renderLight(), camera);
    // The photo for the overlay follows when decoded (only if the user is still on that view).
    const auto path = viewPhotoPath(view);
    if (!path.empty())
        loadPhotoAsync(this, path, [this, view, camera](const QImage& photo) {
            if (currentView() == view && m_viewport->snapped()) m_viewport->snapToView(camera, photo);
        });
}

void MainWindow::refreshViewChoice() {
    auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
    const QSignalBlocker block(m_viewBox);
    const int keep = m_viewBox->currentIndex();
    m_viewBox->clear();
    if (!p) return;
    for (const auto& v : p->project.views) m_viewBox->addItem(QString::fromStdString(v.name));
    m_viewBox->setCurrentIndex(std::clamp(keep, 0, m_viewBox->count() - 1));
}

void MainWindow::refreshProject() {
    auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
    if (!p) return;
    if (m_viewBox->count() != static_cast<int>(p->project.views.size())) {
        refreshViewChoice();
        snapToCurrentView();
    }
    m_photos->show(*p, m_engine->folder());
    QVector<LightDial::MeasuredLight> lights;
    for (const auto& photo : p->project.photos)
        if (photo.view == currentView() && photo.lightLp) lights.push_back({*photo.lightLp, photoState(photo), photo.id});
    m_light->dial()->setMeasured(lights);
    m_viewport->setSettings({p->project.settings.ambient, p->project.settings.depthMapSize, true});
    refreshCalibration();
}

void MainWindow::refreshModel() {
    auto m = m_engine->board() ? m_engine->board()->model() : nullptr;
    m_viewport->setModel(m);
    if (m && m_viewport->mode() == DisplayMode::CoverageGap) m_engine->computeGaps(currentView());
    m_suggestPending = true;  // asked for once the work that refits is done (onFinished)
}

void MainWindow::refreshCalibration() {
    auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
    if (!p || p->project.views.empty()) return;
    const auto selected = m_photos->selectedPhotos();
    const model::Photo* photo = nullptr;
    for (const auto& ph : p->project.photos)
        if ((selected.empty() && ph.view == currentView()) || (!selected.empty() && ph.id == selected.front())) {
            photo = &ph;
            break;
        }
    if (!photo) return;
    const int id = photo->id;
    m_calibrationView = photo->view;
    const auto& camera = p->project.views[static_cast<std::size_t>(photo->view)].camera;
    const QSize fullSize(camera.width, camera.height);
    m_calibration->setPhotoName(QString("Photo %1: %2").arg(id).arg(QString::fromStdString(photo->originalName)));
    auto spheres = p->project.views[static_cast<std::size_t>(photo->view)].spheres;
    auto highlights = photo->highlights;
    if (id == m_calibrationPhoto && !m_calibrationImage.isNull()) {  // the same photo: only its outlines may differ
        m_calibration->editor()->setPhoto(m_calibrationImage, fullSize, std::move(spheres), std::move(highlights));
        return;
    }
    m_calibrationPhoto = id;
    m_calibrationImage = {};
    loadPhotoAsync(this, m_engine->folder().toStdString() + "/" + photo->file,
                   [this, id, fullSize, spheres, highlights](const QImage& image) {
                       if (m_calibrationPhoto != id) return;  // another photo was chosen meanwhile
                       m_calibrationImage = image;
                       m_calibration->editor()->setPhoto(image, fullSize, spheres, highlights);
                   });
}

void MainWindow::onFinished(const QString& what, bool ok, const QString& message) {
    if (!ok) {
        addNotice(2, what + ": " + message);
        // A project that did not open is worth a window of its own; not a cancellation, and never
        // one that blocks (the queue goes on behind it).
        // (A project without its mesh has its own window already: the offer to locate it.)
        const bool offered = std::exchange(m_missingOffered, false) && what == "open";
        if ((what == "open" || what == "new project" || what == "import RTI") && !message.startsWith("cancelled") && !offered) {
            auto* box = new QMessageBox(QMessageBox::Warning, "Relume Studio", message, QMessageBox::Ok, this);
            box->setObjectName("openFailed");
            box->setAttribute(Qt::WA_DeleteOnClose);
            box->open();
        }
        return;
    }
    // The next light after the model changed, once the queue is idle (it simulates every candidate).
    if (m_suggestPending && !m_engine->busy() && what != "suggest") {
        m_suggestPending = false;
        requestSuggestion();
    }
}

int MainWindow::calibrationView() const { return m_calibrationView >= 0 ? m_calibrationView : currentView(); }

void MainWindow::requestSuggestion() {
    auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
    const int view = currentView();
    // Only where it means something: a view placed on the mesh (else the dial says nothing new).
    if (p && view < static_cast<int>(p->project.views.size()) && model::poseAligned(p->project.views[static_cast<std::size_t>(view)]))
        m_engine->suggest(view);
}

void MainWindow::onSessionEvent(const pipeline::Event& e) {
    // The view's camera changed (aligned, imported, or such a change undone): the viewport follows.
    if (const auto* v = std::get_if<pipeline::ViewChanged>(&e); v && v->what == "camera" && v->view == currentView())
        QTimer::singleShot(0, this, [this] { snapToCurrentView(); });
    if (const auto* c = std::get_if<pipeline::ColorCalibrated>(&e); c && !c->cleared)
        m_calibration->setColourReport(c->deltaEBefore, c->deltaEAfter);
    if (const auto* l = std::get_if<pipeline::LightChanged>(&e); l && l->status != model::LightStatus::Ok)
        addNotice(1, QString("photo %1: the light is %2; set it by hand or detect it again (right-click the photo)")
                         .arg(l->photo).arg(model::lightStatusName(l->status)));
}

void MainWindow::addNotice(int severity, const QString& text) {
    static const char* kinds[] = {"", "warning: ", "error: "};
    m_notices->appendPlainText(QString(kinds[std::clamp(severity, 0, 2)]) + text);
    if (severity >= 1) statusBar()->showMessage(text, 8000);
    if (text.contains("ended without finishing"))
        m_notices->appendPlainText("recovered: the project is as of its last committed change; every photo added "
                                   "before the crash is in it (see the History tab)");
}

void MainWindow::rememberRecent(const QString& folder) {
    QSettings settings;
    QStringList recent = settings.value("recent").toStringList();
    recent.removeAll(folder);
    recent.prepend(folder);
    while (recent.size() > kRecentMax) recent.removeLast();
    settings.setValue("recent", recent);
    rebuildRecentMenu();
}

void MainWindow::rebuildRecentMenu() {
    m_recentMenu->clear();
    const QStringList recent = QSettings().value("recent").toStringList();
    for (const QString& folder : recent) m_recentMenu->addAction(folder, this, [this, folder] { openProject(folder); });
    m_recentMenu->setEnabled(!recent.isEmpty());
}

void MainWindow::newProjectDialog() {
    NewProjectWizard wizard(this);
    if (wizard.exec() != QDialog::Accepted) return;
    m_engine->create(wizard.request());
}

void MainWindow::openDialog() {
    const QString folder = QFileDialog::getExistingDirectory(this, "Open a Relume project folder",
                                                             QSettings().value("folders/projects").toString());
    if (folder.isEmpty()) return;
    QSettings().setValue("folders/projects", QFileInfo(folder).absolutePath());
    openProject(folder);
}

void MainWindow::addPhotosDialog() {
    const QStringList files = QFileDialog::getOpenFileNames(
        this, "Add photos to the view", QSettings().value("folders/photos").toString(),
        "Photos (*.jpg *.jpeg *.png *.tif *.tiff *.nef *.cr2 *.arw *.dng);;All files (*)");
    if (files.isEmpty()) return;
    QSettings().setValue("folders/photos", QFileInfo(files.front()).absolutePath());
    addPhotoFiles(files);
}

void MainWindow::importRtiDialog() {
    const QString rti = QFileDialog::getExistingDirectory(this, "RTI folder (photos and one .lp file)");
    if (rti.isEmpty()) return;
    const QString project = QFileDialog::getSaveFileName(this, "New project folder for the import");
    if (project.isEmpty()) return;
    m_engine->importRti(project, rti);
}

void MainWindow::importLightsDialog() {
    const QString lp = QFileDialog::getOpenFileName(this, "Lights of the view's photos", {}, "Light positions (*.lp)");
    if (!lp.isEmpty()) m_engine->importLights(currentView(), lp);
}

void MainWindow::offerToLocate(const QString& folder, const QStringList& files, bool meshMissing) {
    const QString what = meshMissing ? "its mesh" + QString(files.size() > 1 ? QString(" and %1 other file(s)").arg(files.size() - 1) : "")
                                     : QString("%1 file(s)").arg(files.size());
    addNotice(1, QString("%1 is missing %2 (%3%4): locate the folder that holds them (the project is not changed until "
                         "then%5)")
                     .arg(folder, what, files.front(), files.size() > 1 ? ", …" : "",
                          meshMissing ? "; without its mesh it cannot open" : "; the photos missing are left out of the fit"));
    auto* box = new QMessageBox(QMessageBox::Warning, "Relume Studio",
                                QString("%1 is missing %2, for example %3.").arg(QFileInfo(folder).fileName(), what, files.front()),
                                QMessageBox::NoButton, this);
    box->setObjectName("locateFiles");
    box->setInformativeText("If the files were moved, point at the folder that holds them: they are copied back into the project.");
    QPushButton* locate = box->addButton("Locate…", QMessageBox::AcceptRole);
    box->addButton("Not now", QMessageBox::RejectRole);
    box->setAttribute(Qt::WA_DeleteOnClose);
    connect(box, &QMessageBox::buttonClicked, this, [this, locate, folder](QAbstractButton* clicked) {
        if (clicked != locate) return;
        const QString search = QFileDialog::getExistingDirectory(this, "The folder that holds the missing files");
        if (!search.isEmpty()) m_engine->restoreMissingFiles(folder, search);
    });
    m_missingOffered = meshMissing;
    box->open();
}

void MainWindow::suggestAmongCandidates() {
    const QString lp = QFileDialog::getOpenFileName(this, "Candidate light positions (a dome's or a rig's)", {},
                                                    "Light positions (*.lp)");
    if (lp.isEmpty()) return;
    auto file = io::readLp(lp.toStdString());
    if (!file) {
        addNotice(2, QString::fromStdString(file.error().message));
        return;
    }
    QVector<Eigen::Vector3d> candidates;
    for (const auto& e : file->entries) candidates.push_back(e.light);
    m_light->dial()->setCandidates(candidates);
    m_engine->suggest(currentView(), lp);
}

void MainWindow::importCameraDialog() {
    const QString camera = QFileDialog::getOpenFileName(this, "Camera of the view", {}, "Camera JSON (*.json)");
    if (!camera.isEmpty()) m_engine->importCamera(currentView(), camera);
}

void MainWindow::exportDialog(bool gltf) {
    const QString path = QFileDialog::getSaveFileName(this, gltf ? "Export glTF" : "Export PLY", {},
                                                      gltf ? "glTF (*.glb *.gltf)" : "PLY (*.ply)");
    if (!path.isEmpty()) exportTo(path);
}

void MainWindow::setLightDialog(int photo) {
    QDialog dialog(this);
    dialog.setWindowTitle(QString("Light of photo %1").arg(photo));
    auto* azimuth = new QDoubleSpinBox(&dialog);
    azimuth->setSuffix("°");
    auto* elevation = new QDoubleSpinBox(&dialog);
    elevation->setRange(1, 90);  // as the dial: at 0° the lamp lights nothing facing the camera
    elevation->setValue(45);
    elevation->setSuffix("°");
    azimuth->setRange(0, 360);
    if (auto p = m_engine->board() ? m_engine->board()->project() : nullptr)
        if (const auto* known = p->project.findPhoto(photo); known && known->lightLp) {
            const auto ae = model::azimuthElevation(*known->lightLp);
            azimuth->setValue(ae.azimuthDeg);
            elevation->setValue(ae.elevationDeg);
        }
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
    auto* form = new QFormLayout(&dialog);
    form->addRow(new QLabel("In the view's frame: azimuth 0° = image right, 90° = image up", &dialog));
    form->addRow("Azimuth", azimuth);
    form->addRow("Elevation", elevation);
    form->addRow(buttons);
    connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    if (dialog.exec() == QDialog::Accepted)
        m_engine->setLight(photo, lightFromAzimuthElevation(azimuth->value(), elevation->value()));
}

void MainWindow::closeEvent(QCloseEvent* e) {
    if (m_engine->busy() &&
        QMessageBox::question(this, "Relume Studio", "Work is running. Cancel it and quit? Everything committed so far is kept.") !=
            QMessageBox::Yes) {
        e->ignore();
        return;
    }
    m_engine->cancel();  // the running command and the queued ones: nothing half done is kept
    QSettings settings;
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
    e->accept();
}

void MainWindow::dragEnterEvent(QDragEnterEvent* e) {
    if (e->mimeData()->hasUrls()) e->acceptProposedAction();
}

void MainWindow::dropEvent(QDropEvent* e) {
    QStringList files;
    for (const QUrl& url : e->mimeData()->urls())
        if (url.isLocalFile()) files << url.toLocalFile();
    if (files.isEmpty()) return;
    e->acceptProposedAction();
    if (files.size() == 1 && QFileInfo(files.front()).isDir()) {
        if (isProjectFolder(files.front())) openProject(files.front());
        else addNotice(2, files.front() + " is not a Relume project (no project.json); to import an RTI folder use File ▸ "
                                          "Import RTI folder");
        return;
    }
    addPhotoFiles(files);
}

}  // namespace relume::studio
