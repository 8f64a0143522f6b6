#pragma once
// The studio's tethered camera: it owns the camera thread (capture/camera_thread.h), brings the
// thread's events to the GUI thread as signals, and hands the shots' files to the Engine, which
// registers and processes them on its worker. The Capture dock and the space bar talk to this,
// never to the camera.
#include <QImage>
#include <QObject>
#include <QString>
#include <QStringList>
#include <functional>
#include <memory>

#include "capture/camera_thread.h"

namespace relume::studio {

class Engine;

class CaptureController : public QObject {
    Q_OBJECT
public:
    using DriverFactory = std::function<std::unique_ptr<capture::CameraDriver>()>;
    // The camera driver comes from `factory` (libgphoto2 by default; tests give another).
    explicit CaptureController(Engine& engine, QObject* parent = nullptr);
    ~CaptureController() override;

    void setDriverFactory(DriverFactory factory) { m_factory = std::move(factory); }
    void setOptions(const capture::CameraThreadOptions& options) { m_options = options; }

    // Starts the camera thread for the open project's `view` and connects to the camera `wanted`
    // names (empty: the only one).
    void connectCamera(int view, const QString& wanted = {});
    void disconnectCamera();
    bool active() const { return m_camera != nullptr; }
    bool connected() const { return m_connected; }
    void shoot();
    void readSettings();
    void writeSetting(const QString& key, const QString& value);
    void setLiveView(bool on);
    // Asks the desktop's file manager to let go of the camera (`gio mount -s gphoto2`, what
    // gphoto2's maintainers advise); false with the reason when it could not.
    static bool releaseFromFileManager(QString* message);

signals:
    void connectedChanged(bool connected, const QString& camera, const QString& targetNote);
    void connectFailed(const QString& message, bool heldByAnotherProgram);
    void lost(const QString& message);
    void settingRead(const QString& key, const QString& label, const QStringList& choices, const QString& value,
                     const QString& error);
    void settingRefused(const QString& key, const QString& message);
    void stateRead(const QString& battery, const QString& shotsLeft);
    void previewFrame(const QImage& frame);
    void liveViewStopped(const QString& reason);  // empty when asked to stop
    void exposureStarted();
    void exposureEnded();
    void fileFailed(const QString& file, const QString& message);
    void shotFailed(int shot, const QString& message);

private:
    void onEvent(const capture::CaptureEvent& e);

    Engine& m_engine;
    DriverFactory m_factory;
    capture::CameraThreadOptions m_options;
    std::unique_ptr<capture::CameraThread> m_camera;
    bool m_connected = false;
    bool m_exposing = false;
    // Counts camera threads: an event queued by a thread already gone is dropped.
    std::uint64_t m_generation = 0;
};

}  // namespace relume::studio
