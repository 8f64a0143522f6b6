#pragma once
// The one thread that owns the camera. Nothing else calls the camera driver (libgphoto2 serves
// one caller at a time): clients, the CLI and the studio, post commands, which run in order, and
// receive events, which are called on the camera thread (a client hands them on to its own).
//
// Between commands the thread listens for shots made with the camera's own button, or runs live
// view at its rate (paused for a shot). When the camera stops answering, the shot in flight is
// reported, nothing partial is registered (staging.h), and the thread looks for the camera again
// every second, reconnecting to the same body (port and serial) when it is plugged back.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "capture/camera.h"
#include "capture/tether.h"

namespace relume::capture {

struct CameraConnected {
    CameraInfo camera;
    std::string targetNote;  // where shots are kept (Tether::prepare)
    bool reconnected = false;
};
// Published before the ShotFinished of the shot that lost the camera.
struct CameraLost {
    Error error;             // why: the failing call's message
    bool searching = true;   // the thread looks for it again
};
struct ConnectFailed {
    Error error;             // NoCamera, SeveralCameras, CameraHeld...
};
struct ShotStarted {
    int shot = 0;            // 1, 2, ... in this thread's life
};
// One file of a shot, downloaded and verified (staged), or not kept (error).
struct FileArrived {
    int shot = 0;            // 0: made with the camera's button while idle
    FileOutcome outcome;
};
struct ShotFinished {
    int shot = 0;
    int files = 0;           // kept
    Status status;           // why the shot failed (its kept files stand)
    double seconds = 0;      // trigger to last file staged
};
struct SettingRead {
    Expected<CameraSetting> setting;
    std::string key;
};
struct SettingWritten {
    std::string key, value;
    Status status;
};
struct StateRead {
    Expected<CameraState> state;
};
struct PreviewFrame {
    std::vector<unsigned char> jpeg;
};
struct LiveViewStopped {
    Status reason;           // NotSupported, or the failure that ended it; ok when asked to stop
};

using CaptureEvent = std::variant<CameraConnected, CameraLost, ConnectFailed, ShotStarted, FileArrived, ShotFinished,
                                  SettingRead, SettingWritten, StateRead, PreviewFrame, LiveViewStopped>;
using CaptureEventHandler = std::function<void(const CaptureEvent&)>;

struct CameraThreadOptions {
    TetherOptions tether;
    int idlePollMs = 100;      // how long each idle wait for button shots lasts
    int redetectMs = 1000;     // how often a lost camera is looked for
    double liveViewFps = 15;   // the live view's cap
    int liveViewEventEveryMs = 1000;  // events polled this rarely during live view (each poll may cost 300 ms)
};

class CameraThread {
public:
    // Shots go into `project` (its incoming/ folder) for `view`. `onEvent` runs on the camera thread.
    CameraThread(std::unique_ptr<CameraDriver> driver, std::filesystem::path project, int view,
                 CaptureEventHandler onEvent, CameraThreadOptions options = {});
    ~CameraThread();  // stops after the command running, disconnects, joins
    CameraThread(const CameraThread&) = delete;
    CameraThread& operator=(const CameraThread&) = delete;

    // Each queues one command and returns at once.
    void connect(std::string wanted = "");  // a key, serial, port or model; empty: the only camera
    void disconnect();
    void shoot();
    void readSetting(std::string key);
    void writeSetting(std::string key, std::string value);
    void readState();
    void startLiveView();
    void stopLiveView();
    void setView(int view);

    // Commands queued and not yet started.
    std::size_t pending() const;

private:
    using Command = std::function<void()>;
    void post(Command c);
    void run();
    void idle();
    void connectNow(const std::string& wanted, bool again);
    void lose(const Error& e);
    // The lost camera came back held by another program: said once, while it stays so.
    void reportHeld();
    void publish(CaptureEvent e) { m_onEvent(e); }
    void onFile(int shot, FileOutcome out, int& kept);

    std::unique_ptr<CameraDriver> m_driver;
    std::filesystem::path m_project;
    std::atomic<int> m_view;
    CaptureEventHandler m_onEvent;
    CameraThreadOptions m_options;

    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::deque<Command> m_queue;
    bool m_stop = false;

    // Camera-thread state.
    std::unique_ptr<Tether> m_tether;
    std::optional<CameraInfo> m_lost;  // looked for again while set
    bool m_heldReported = false;
    std::chrono::steady_clock::time_point m_lastDetect{};
    bool m_liveView = false;
    std::chrono::steady_clock::time_point m_lastFrame{}, m_lastLiveEvents{};
    int m_shots = 0;

    std::thread m_thread;  // last: starts once everything above exists
};

}  // namespace relume::capture
