#include "capture_controller.h"

#include <QMetaObject>
#include <QProcess>

#include "capture/gphoto_camera.h"
#include "engine.h"

namespace relume::studio {
namespace {
QString q(const std::string& s) { return QString::fromStdString(s); }
}  // namespace

CaptureController::CaptureController(Engine& engine, QObject* parent)
    : QObject(parent), m_engine(engine), m_factory([] { return capture::gphotoDriver(); }) {}

CaptureController::~CaptureController() { disconnectCamera(); }

void CaptureController::connectCamera(int view, const QString& wanted) {
    disconnectCamera();
    m_engine.startCapture(view);
    // The thread's events arrive on the camera thread: queued to this object's, the GUI's.
    const std::uint64_t generation = ++m_generation;
    m_camera = std::make_unique<capture::CameraThread>(
        m_factory(), m_engine.folder().toStdString(), view,
        [this, generation](const capture::CaptureEvent& e) {
            QMetaObject::invokeMethod(this, [this, e, generation] {
                if (generation == m_generation) onEvent(e);
            }, Qt::QueuedConnection);
        },
        m_options);
    m_camera->connect(wanted.toStdString());
}

void CaptureController::disconnectCamera() {
    if (!m_camera) return;
    ++m_generation;    // what the old thread still has queued is not this connection's
    m_camera.reset();  // joins: the shot in flight finishes first
    m_engine.stopCapture();
    if (m_exposing) emit exposureEnded();
    m_exposing = false;
    if (m_connected) {
        m_connected = false;
        emit connectedChanged(false, {}, {});
    }
}

void CaptureController::shoot() {
    if (!m_camera || !m_connected) return;
    m_exposing = true;
    emit exposureStarted();
    m_camera->shoot();
}

void CaptureController::readSettings() {
    if (!m_camera) return;
    for (const auto& key : capture::operatorSettingKeys()) m_camera->readSetting(key);
    m_camera->readState();
}

void CaptureController::writeSetting(const QString& key, const QString& value) {
    if (m_camera) m_camera->writeSetting(key.toStdString(), value.toStdString());
}

void CaptureController::setLiveView(bool on) {
    if (!m_camera) return;
    if (on) m_camera->startLiveView();
    else m_camera->stopLiveView();
}

bool CaptureController::releaseFromFileManager(QString* message) {
    QProcess gio;
    gio.start("gio", {"mount", "-s", "gphoto2"});
    if (!gio.waitForFinished(10000) || gio.exitStatus() != QProcess::NormalExit || gio.exitCode() != 0) {
        if (message)
            *message = gio.error() == QProcess::FailedToStart
                           ? QString("the file manager's tool (gio) is not installed: unplug the camera, close the file "
                                     "manager's window for it, plug it back and connect")
                           : QString("the file manager did not let the camera go (%1): eject the camera in the file "
                                     "manager, then connect again")
                                 .arg(QString::fromLocal8Bit(gio.readAllStandardError()).trimmed());
        return false;
    }
    return true;
}

void CaptureController::onEvent(const capture::CaptureEvent& e) {
    if (const auto* c = std::get_if<capture::CameraConnected>(&e)) {
        m_connected = true;
        emit connectedChanged(true, q(c->camera.model + " (" + c->camera.key() + ")"), q(c->targetNote));
        readSettings();
    } else if (const auto* f = std::get_if<capture::ConnectFailed>(&e)) {
        // Torn down before telling: a slot may connect again (the offer to release a held camera).
        const Error error = f->error;
        disconnectCamera();
        emit connectFailed(q(error.message), error.code == ErrorCode::CameraHeld);
    } else if (const auto* l = std::get_if<capture::CameraLost>(&e)) {
        m_connected = false;
        emit lost(q(l->error.message));
        emit connectedChanged(false, {}, {});
    } else if (const auto* a = std::get_if<capture::FileArrived>(&e)) {
        if (m_exposing) {
            m_exposing = false;
            emit exposureEnded();  // the light of the screen may come back: the exposure is over
        }
        if (!a->outcome.staged) emit fileFailed(q(a->outcome.file.name), q(a->outcome.staged.error().message));
        m_engine.captureEvent(e);
    } else if (const auto* s = std::get_if<capture::ShotFinished>(&e)) {
        if (m_exposing) {
            m_exposing = false;
            emit exposureEnded();
        }
        if (!s->status) emit shotFailed(s->shot, q(s->status.error().message));
        m_engine.captureEvent(e);
        if (m_camera) m_camera->readState();  // shots left on the card
    } else if (const auto* r = std::get_if<capture::SettingRead>(&e)) {
        if (r->setting) {
            QStringList choices;
            for (const auto& choice : r->setting->choices) choices << q(choice);
            emit settingRead(q(r->key), q(r->setting->label), choices, q(r->setting->value), {});
        } else {
            emit settingRead(q(r->key), {}, {}, {}, q(r->setting.error().message));
        }
    } else if (const auto* w = std::get_if<capture::SettingWritten>(&e)) {
        if (!w->status) emit settingRefused(q(w->key), q(w->status.error().message));
    } else if (const auto* st = std::get_if<capture::StateRead>(&e)) {
        if (st->state)
            emit stateRead(q(st->state->battery.value_or("not reported")),
                           st->state->shotsLeft ? QString::number(*st->state->shotsLeft)
                                                : QString(st->state->hasCard ? "not reported" : "no card"));
    } else if (const auto* p = std::get_if<capture::PreviewFrame>(&e)) {
        QImage frame;
        if (frame.loadFromData(p->jpeg.data(), static_cast<int>(p->jpeg.size()))) emit previewFrame(frame);
    } else if (const auto* v = std::get_if<capture::LiveViewStopped>(&e)) {
        emit liveViewStopped(v->reason ? QString() : q(v->reason.error().message));
    }
}

}  // namespace relume::studio
