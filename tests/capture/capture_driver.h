#pragma once
// Runs a capture in a test as a client does: the camera on its thread, its events through an
// inbox to this thread, which owns the session and registers and processes each shot.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "capture/camera_thread.h"
#include "pipeline/capture_run.h"

namespace relume::test {

struct CaptureLog {
    std::vector<capture::CaptureEvent> events;
    std::vector<pipeline::ShotReport> shots;
    std::vector<std::string> skipped, notRegistered;
    bool connected = false;
    int lost = 0, reconnected = 0;
    std::vector<Error> shotErrors;   // ShotFinished failures
    std::vector<Error> fileErrors;   // files not kept
    std::optional<Error> connectError;
    std::string targetNote;
};

// Options that keep tests quick: short quiet periods, fast re-detection, no suggestion.
capture::CameraThreadOptions quickCameraOptions();
pipeline::ShotOptions quickShotOptions();

class CaptureDriver {
public:
    CaptureDriver(pipeline::Session& session, std::unique_ptr<capture::CameraDriver> driver, int view = 0,
                  pipeline::ShotOptions shotOptions = quickShotOptions(),
                  capture::CameraThreadOptions cameraOptions = quickCameraOptions());
    ~CaptureDriver();

    // Connects; false when the connection failed (log().connectError says why).
    bool connect(const std::string& wanted = "");
    // One shot, waited for until its ShotFinished has been handled (and a lost camera is back,
    // when it comes back within `reconnectWait`). `beforeShot` runs on this thread first.
    void shoot(std::chrono::milliseconds reconnectWait = std::chrono::milliseconds(3000));
    // Handles events for a while (button shots, live view).
    void pump(std::chrono::milliseconds duration);
    // Handles events until `done` holds or the time is up; returns whether it held.
    bool pumpUntil(const std::function<bool()>& done, std::chrono::milliseconds limit);

    capture::CameraThread& camera() { return *m_camera; }
    pipeline::CaptureRun& run() { return *m_run; }
    const CaptureLog& log() const { return m_log; }

private:
    void handle(const capture::CaptureEvent& e);

    pipeline::Session& m_session;
    CaptureLog m_log;
    pipeline::Inbox m_inbox;
    std::unique_ptr<pipeline::CaptureRun> m_run;
    std::unique_ptr<capture::CameraThread> m_camera;
    int m_finished = 0;  // shots (> 0) finished
};

}  // namespace relume::test
