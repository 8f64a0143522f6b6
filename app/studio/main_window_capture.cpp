// The main window's tethered capture: the Capture dock, the space bar, the screen blanked during
// exposures, the offer to release a camera the file manager holds, and each processed shot shown.
#include <QDockWidget>
#include <QLabel>
#include <QMessageBox>
#include <QPushButton>
#include <QShortcut>

#include "capture_controller.h"
#include "engine.h"
#include "main_window.h"
#include "panels/capture_panel.h"
#include "screen_blanker.h"

namespace relume::studio {

void MainWindow::buildCaptureDock() {
    m_capture = new CaptureController(*m_engine, this);
    m_capturePanel = new CapturePanel(*m_capture, this);
    m_blanker = new ScreenBlanker(this);
    auto* d = new QDockWidget("Capture", this);
    d->setObjectName("captureDock");
    d->setWidget(m_capturePanel);
    addDockWidget(Qt::RightDockWidgetArea, d);
    if (auto* calibration = findChild<QDockWidget*>("calibrationDock")) tabifyDockWidget(calibration, d);

    connect(m_capturePanel, &CapturePanel::connectRequested, this, [this](int view) { m_capture->connectCamera(view); });
    connect(m_capturePanel, &CapturePanel::releaseRequested, this, &MainWindow::offerToReleaseCamera);
    // The space bar shoots, as on the tethering tools operators know; only with a camera connected.
    auto* space = new QShortcut(QKeySequence(Qt::Key_Space), this);
    connect(space, &QShortcut::activated, this, [this] {
        if (m_capture->connected() && m_capturePanel->shootButton()->isEnabled()) m_capture->shoot();
    });
    connect(m_capture, &CaptureController::exposureStarted, this, [this] {
        if (m_capturePanel->blankDuringExposure()) m_blanker->blank();
    });
    connect(m_capture, &CaptureController::exposureEnded, m_blanker, &ScreenBlanker::unblank);
    connect(m_capture, &CaptureController::lost, this, [this](const QString& message) { addNotice(1, message); });
    connect(m_capture, &CaptureController::fileFailed, this,
            [this](const QString& file, const QString& message) { addNotice(2, file + ": " + message); });
    connect(m_capture, &CaptureController::shotFailed, this, [this](int, const QString& message) { addNotice(2, message); });
    connect(m_engine, &Engine::shotProcessed, this, [this](int photo, const QString& file, const QString& summary, bool ok) {
        auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
        QString path;
        if (p)
            if (const auto* ph = p->project.findPhoto(photo)) path = m_engine->folder() + "/" + QString::fromStdString(ph->file);
        m_capturePanel->showShot(path, file, summary, ok);
        m_stage->setText(file + ": " + summary);
    });
    const auto refresh = [this] {
        auto p = m_engine->board() ? m_engine->board()->project() : nullptr;
        QStringList views;
        if (p)
            for (const auto& v : p->project.views) views << QString::fromStdString(v.name);
        m_capturePanel->setProject(views, currentView(), m_engine->writable());
    };
    connect(m_engine, &Engine::opened, this, refresh);
    connect(m_engine, &Engine::closed, this, [this, refresh] {
        m_capture->disconnectCamera();
        refresh();
    });
}

void MainWindow::offerToReleaseCamera() {
    QMessageBox box(QMessageBox::Question, "Camera held by another program",
                    "Another program holds the camera: usually the desktop's file manager, which mounted it as a "
                    "drive when it was plugged in.\n\nRelease it from the file manager and connect again?",
                    QMessageBox::NoButton, this);
    auto* release = box.addButton("Release and connect", QMessageBox::AcceptRole);
    box.addButton(QMessageBox::Cancel);
    box.exec();
    if (box.clickedButton() != release) return;
    QString why;
    if (!CaptureController::releaseFromFileManager(&why)) {
        QMessageBox::warning(this, "Camera still held", why);
        return;
    }
    m_capture->connectCamera(currentView());
}

}  // namespace relume::studio
