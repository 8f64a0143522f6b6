#include "panels/capture_panel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QFormLayout>
#include <QImageReader>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QVBoxLayout>

#include "capture_controller.h"
#include "panels/clipping.h"

namespace relume::studio {
namespace {

const char* settingLabel(const QString& key) {
    if (key == "iso") return "ISO";
    if (key == "shutter") return "Shutter";
    if (key == "aperture") return "Aperture";
    if (key == "format") return "Format";
    if (key == "whitebalance") return "White balance";
    if (key == "target") return "Capture target";
    return "";
}

}  // namespace

CapturePanel::CapturePanel(CaptureController& controller, QWidget* parent) : QWidget(parent), m_controller(controller) {
    setObjectName("capturePanel");
    // In a scroll area: a short dock scrolls instead of squeezing the previews over the text.
    auto* outer = new QVBoxLayout(this);
    outer->setContentsMargins(0, 0, 0, 0);
    auto* scroll = new QScrollArea(this);
    scroll->setWidgetResizable(true);
    scroll->setFrameShape(QFrame::NoFrame);
    auto* body = new QWidget(scroll);
    scroll->setWidget(body);
    outer->addWidget(scroll);
    auto* layout = new QVBoxLayout(body);
    auto* top = new QHBoxLayout;
    m_view = new QComboBox(this);
    m_view->setToolTip("The view the shots belong to: the camera must not move between its shots");
    m_connect = new QPushButton("Connect camera", this);
    m_connect->setObjectName("captureConnect");
    top->addWidget(m_view, 1);
    top->addWidget(m_connect);
    layout->addLayout(top);
    m_status = new QLabel("No camera connected. Plug it in by USB, switch it on, then Connect.", this);
    m_status->setObjectName("captureStatus");
    m_status->setWordWrap(true);
    layout->addWidget(m_status);
    m_state = new QLabel(this);
    layout->addWidget(m_state);

    m_form = new QFormLayout;
    for (const QString key : {"iso", "shutter", "aperture", "format", "whitebalance", "target"}) {
        auto* box = new QComboBox(this);
        box->setObjectName("captureSetting_" + key);
        box->setEnabled(false);
        m_settings.insert(key, box);
        m_form->addRow(settingLabel(key), box);
        // One setting written at a time, when the operator picks a value.
        connect(box, &QComboBox::activated, this, [this, key, box] { m_controller.writeSetting(key, box->currentText()); });
    }
    layout->addLayout(m_form);

    m_liveView = new QCheckBox("Live view", this);
    m_liveView->setObjectName("captureLiveView");
    m_liveView->setEnabled(false);
    layout->addWidget(m_liveView);
    m_preview = new QLabel(this);
    m_preview->setObjectName("capturePreview");
    m_preview->setMinimumSize(240, 160);
    m_preview->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    m_preview->setAlignment(Qt::AlignCenter);
    m_preview->setToolTip("Live view: clipped pixels are red");
    layout->addWidget(m_preview);
    m_histogram = new HistogramView(this);
    layout->addWidget(m_histogram);

    m_shoot = new QPushButton("Shoot  (Space)", this);
    m_shoot->setObjectName("captureShoot");
    m_shoot->setEnabled(false);
    layout->addWidget(m_shoot);
    m_blank = new QCheckBox("Blank the screen during the exposure", this);
    m_blank->setToolTip("The monitor's light reaches the object; in a dark room it shows in every photo");
    layout->addWidget(m_blank);
    m_lastShot = new QLabel(this);
    m_lastShot->setObjectName("captureLastShot");
    m_lastShot->setMinimumSize(240, 160);
    m_lastShot->setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Fixed);
    m_lastShot->setAlignment(Qt::AlignCenter);
    layout->addWidget(m_lastShot);
    m_lastText = new QLabel(this);
    m_lastText->setWordWrap(true);
    layout->addWidget(m_lastText);
    layout->addStretch(1);

    connect(m_connect, &QPushButton::clicked, this, [this] {
        if (m_controller.active()) m_controller.disconnectCamera();
        else emit connectRequested(m_view->currentIndex());
    });
    connect(m_shoot, &QPushButton::clicked, &m_controller, &CaptureController::shoot);
    connect(m_liveView, &QCheckBox::toggled, &m_controller, &CaptureController::setLiveView);
    connect(&m_controller, &CaptureController::connectedChanged, this, &CapturePanel::setConnected);
    connect(&m_controller, &CaptureController::connectFailed, this, [this](const QString& message, bool held) {
        m_status->setText(message);
        m_connect->setText("Connect camera");
        if (held) emit releaseRequested();
    });
    connect(&m_controller, &CaptureController::lost, this, [this](const QString& message) {
        m_status->setText(message + "\nWaiting for the camera to come back: capture resumes by itself.");
    });
    connect(&m_controller, &CaptureController::settingRead, this,
            [this](const QString& key, const QString&, const QStringList& choices, const QString& value, const QString& error) {
                QComboBox* box = m_settings.value(key, nullptr);
                if (!box) return;
                box->clear();
                if (!error.isEmpty()) {
                    box->addItem("not offered by this camera");
                    box->setEnabled(false);
                    return;
                }
                box->addItems(choices.isEmpty() ? QStringList{value} : choices);
                box->setCurrentText(value);
                box->setEnabled(m_connected && !choices.isEmpty());
            });
    connect(&m_controller, &CaptureController::settingRefused, this,
            [this](const QString&, const QString& message) { m_status->setText(message); });
    connect(&m_controller, &CaptureController::stateRead, this, [this](const QString& battery, const QString& shotsLeft) {
        m_state->setText("Battery " + battery + " · shots left " + shotsLeft);
    });
    connect(&m_controller, &CaptureController::previewFrame, this, [this](const QImage& frame) {
        ++m_frames;
        showFrame(frame, m_preview, true);
    });
    connect(&m_controller, &CaptureController::liveViewStopped, this, [this](const QString& reason) {
        if (reason.isEmpty()) return;
        m_liveView->blockSignals(true);
        m_liveView->setChecked(false);
        m_liveView->blockSignals(false);
        m_status->setText("Live view stopped: " + reason);
    });
    connect(&m_controller, &CaptureController::fileFailed, this, [this](const QString& file, const QString& message) {
        m_lastText->setText(file + " was not kept: " + message);
    });
    connect(&m_controller, &CaptureController::shotFailed, this,
            [this](int, const QString& message) { m_lastText->setText("The shot failed: " + message); });
}

void CapturePanel::setProject(const QStringList& views, int currentView, bool writable) {
    m_view->clear();
    m_view->addItems(views);
    if (currentView >= 0 && currentView < views.size()) m_view->setCurrentIndex(currentView);
    m_writable = writable;
    m_connect->setEnabled(writable && !views.isEmpty());
    if (!writable && !views.isEmpty()) m_status->setText("The project is open for reading: shots cannot be added");
    if (views.isEmpty()) m_status->setText("Open a project with a view to capture into");
}

void CapturePanel::setConnected(bool connected, const QString& camera, const QString& note) {
    m_connected = connected;
    m_connect->setText(m_controller.active() ? "Disconnect" : "Connect camera");
    m_shoot->setEnabled(connected && m_writable);
    m_liveView->setEnabled(connected);
    m_view->setEnabled(!m_controller.active());
    if (connected) {
        QString where = note;
        if (!where.isEmpty()) where[0] = where[0].toUpper();
        m_status->setText("Connected to " + camera + ".\n" + where + ".");
    }
    for (auto* box : m_settings) box->setEnabled(connected && box->count() > 1);
}

bool CapturePanel::blankDuringExposure() const { return m_blank->isChecked(); }

void CapturePanel::showFrame(const QImage& frame, QLabel* target, bool histogram) {
    const QImage small = frame.scaled(target->width(), target->height(), Qt::KeepAspectRatio, Qt::FastTransformation);
    double clipped = 0;
    target->setPixmap(QPixmap::fromImage(withClipping(small, &clipped)));
    if (histogram) m_histogram->setHistogram(rgbHistogram(small));
}

void CapturePanel::showShot(const QString& photoFile, const QString& file, const QString& summary, bool ok) {
    // A quick look: JPEG decoders scale while decoding, so a 24-megapixel shot costs little here.
    QImageReader reader(photoFile);
    QImage shot;
    if (reader.canRead()) {
        const QSize full = reader.size();
        if (full.isValid()) reader.setScaledSize(full.scaled(m_lastShot->size(), Qt::KeepAspectRatio));
        shot = reader.read();
    }
    if (!shot.isNull()) {
        double clipped = 0;
        m_lastShot->setPixmap(QPixmap::fromImage(withClipping(shot, &clipped)));
        m_lastText->setText(file + (ok ? "" : " (not used)") + ": " + summary +
                            (clipped > 0.001 ? QString("; %1 % clipped").arg(100 * clipped, 0, 'f', 1) : QString()));
        if (!m_liveView->isChecked()) m_histogram->setHistogram(rgbHistogram(shot));
    } else {
        m_lastShot->setText(file + "\n(no preview of this format here)");
        m_lastText->setText(file + (ok ? "" : " (not used)") + ": " + summary);
    }
}

}  // namespace relume::studio
