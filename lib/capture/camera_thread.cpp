#include "capture/camera_thread.h"

namespace relume::capture {
using Clock = std::chrono::steady_clock;

CameraThread::CameraThread(std::unique_ptr<CameraDriver> driver, std::filesystem::path project, int view,
                           CaptureEventHandler onEvent, CameraThreadOptions options)
    : m_driver(std::move(driver)),
      m_project(std::move(project)),
      m_view(view),
      m_onEvent(std::move(onEvent)),
      m_options(options),
      m_thread([this] { run(); }) {}

CameraThread::~CameraThread() {
    {
        std::lock_guard lock(m_mutex);
        m_stop = true;
        m_queue.clear();
    }
    m_wake.notify_all();
    m_thread.join();
}

void CameraThread::post(Command c) {
    {
        std::lock_guard lock(m_mutex);
        m_queue.push_back(std::move(c));
    }
    m_wake.notify_all();
}

std::size_t CameraThread::pending() const {
    std::lock_guard lock(m_mutex);
    return m_queue.size();
}

void CameraThread::connect(std::string wanted) {
    post([this, wanted] { connectNow(wanted, false); });
}

void CameraThread::disconnect() {
    post([this] {
        m_lost.reset();
        m_liveView = false;
        m_tether.reset();
    });
}

void CameraThread::setView(int view) { m_view = view; }

void CameraThread::onFile(int shot, FileOutcome out, int& kept) {
    if (out.staged) ++kept;
    publish(FileArrived{shot, std::move(out)});
}

void CameraThread::shoot() {
    post([this] {
        const int shot = ++m_shots;
        publish(ShotStarted{shot});
        if (!m_tether) {
            publish(ShotFinished{shot, 0,
                              fail(ErrorCode::NoCamera, m_lost ? "the camera is disconnected; the shot was not taken. "
                                                                 "Plug it back in: capture resumes by itself"
                                                               : "no camera is connected; the shot was not taken"),
                              0});
            return;
        }
        const bool wasLive = m_liveView;
        if (wasLive) (void)m_tether->camera().endPreview();  // live view pauses for the exposure
        const auto started = Clock::now();
        int kept = 0;
        auto st = m_tether->shoot(m_project, m_view, [&](FileOutcome out) { onFile(shot, std::move(out), kept); });
        const double seconds = std::chrono::duration<double>(Clock::now() - started).count();
        // A camera gone is said before the shot's end, so that a client deciding on ShotFinished
        // whether to shoot again already knows there is no camera to shoot with.
        if (!st && st.error().code == ErrorCode::CameraGone) lose(st.error());
        publish(ShotFinished{shot, kept, st, seconds});
        m_liveView = wasLive && m_tether != nullptr;
    });
}

void CameraThread::readSetting(std::string key) {
    post([this, key] {
        if (!m_tether) return publish(SettingRead{fail(ErrorCode::NoCamera, "no camera is connected"), key});
        publish(SettingRead{m_tether->camera().setting(key), key});
    });
}

void CameraThread::writeSetting(std::string key, std::string value) {
    post([this, key, value] {
        if (!m_tether) return publish(SettingWritten{key, value, fail(ErrorCode::NoCamera, "no camera is connected")});
        auto st = m_tether->retryBusy([&] { return m_tether->camera().setSetting(key, value); });
        publish(SettingWritten{key, value, st});
        publish(SettingRead{m_tether->camera().setting(key), key});  // what the camera took
    });
}

void CameraThread::readState() {
    post([this] {
        if (!m_tether) return publish(StateRead{fail(ErrorCode::NoCamera, "no camera is connected")});
        publish(StateRead{m_tether->camera().state()});
    });
}

void CameraThread::startLiveView() {
    post([this] {
        if (!m_tether) return publish(LiveViewStopped{fail(ErrorCode::NoCamera, "no camera is connected")});
        m_liveView = true;
        m_lastFrame = {};
        m_lastLiveEvents = Clock::now();
    });
}

void CameraThread::stopLiveView() {
    post([this] {
        if (!m_liveView) return;
        m_liveView = false;
        if (m_tether) (void)m_tether->camera().endPreview();
        publish(LiveViewStopped{{}});
    });
}

void CameraThread::connectNow(const std::string& wanted, bool again) {
    m_tether.reset();
    auto found = m_driver->detect();
    if (!found) return publish(ConnectFailed{found.error()});
    Expected<CameraInfo> chosen = fail("");
    if (again) {
        chosen = fail(ErrorCode::NoCamera, "not back yet");
        bool heldBack = false;
        for (const auto& c : *found) {
            if (c.sameCamera(*m_lost)) chosen = c;
            heldBack = heldBack || (c.model == m_lost->model && c.serial.empty());  // its serial unreadable
        }
        if (!chosen) {  // still away, or back but held: looked for again later
            if (heldBack) reportHeld();
            return;
        }
    } else {
        chosen = chooseCamera(*found, wanted);
        if (!chosen) return publish(ConnectFailed{chosen.error()});
    }
    auto camera = m_driver->open(*chosen);
    if (!camera) {
        if (!again) publish(ConnectFailed{camera.error()});
        else if (camera.error().code == ErrorCode::CameraHeld) reportHeld();
        return;
    }
    auto tether = std::make_unique<Tether>(std::move(*camera), m_options.tether);
    auto note = tether->prepare();
    if (!note) {
        if (!again) publish(ConnectFailed{note.error()});
        return;
    }
    m_tether = std::move(tether);
    m_lost.reset();
    m_heldReported = false;
    publish(CameraConnected{m_tether->info(), *note, again});
}

void CameraThread::reportHeld() {
    if (m_heldReported) return;
    m_heldReported = true;
    publish(CameraLost{Error{"the camera is back, but another program holds it: usually the desktop's file manager, "
                             "which mounted it again. Eject it there (or run `gio mount -s gphoto2`); capture resumes "
                             "once it is free",
                             ErrorCode::CameraHeld},
                       true});
}

void CameraThread::lose(const Error& e) {
    if (!m_tether) return;
    m_lost = m_tether->info();
    m_liveView = false;
    m_tether.reset();  // a camera that was unplugged comes back as a new one (libgphoto2#601)
    m_lastDetect = Clock::now();
    publish(CameraLost{e, true});
}

void CameraThread::idle() {
    if (!m_tether) {
        if (m_lost && Clock::now() - m_lastDetect >= std::chrono::milliseconds(m_options.redetectMs)) {
            m_lastDetect = Clock::now();
            connectNow("", true);
        }
        return;
    }
    int kept = 0;
    if (m_liveView) {
        const auto frameGap = std::chrono::duration<double>(1.0 / std::max(0.1, m_options.liveViewFps));
        if (Clock::now() - m_lastFrame >= frameGap) {
            m_lastFrame = Clock::now();
            auto frame = m_tether->camera().preview();
            if (!frame) {
                m_liveView = false;
                const bool gone = frame.error().code == ErrorCode::CameraGone;
                publish(LiveViewStopped{std::unexpected(frame.error())});
                if (gone) lose(frame.error());
                return;
            }
            publish(PreviewFrame{std::move(*frame)});
        }
        // Shots made with the button still count, but events are polled rarely: each poll can
        // cost a frame's time on some bodies (libgphoto2#342).
        if (Clock::now() - m_lastLiveEvents < std::chrono::milliseconds(m_options.liveViewEventEveryMs)) return;
        m_lastLiveEvents = Clock::now();
        int arrived = 0;
        auto st = m_tether->listen(1, m_project, m_view, [&](FileOutcome out) {
            ++arrived;
            onFile(0, std::move(out), kept);
        });
        if (!st && st.error().code == ErrorCode::CameraGone) lose(st.error());
        if (arrived > 0) publish(ShotFinished{0, kept, st, 0});
        return;
    }
    int arrived = 0;
    auto st = m_tether->listen(m_options.idlePollMs, m_project, m_view, [&](FileOutcome out) {
        ++arrived;
        onFile(0, std::move(out), kept);
    });
    if (!st && st.error().code == ErrorCode::CameraGone) lose(st.error());
    if (arrived > 0) publish(ShotFinished{0, kept, st, 0});  // a shot made with the camera's button
}

void CameraThread::run() {
    for (;;) {
        Command next;
        {
            std::unique_lock lock(m_mutex);
            if (m_queue.empty() && !m_stop) {
                // Connected, the idle work waits on the camera itself; lost, it looks again now and then.
                if (m_tether) m_wake.wait_for(lock, std::chrono::milliseconds(1));
                else if (m_lost) m_wake.wait_for(lock, std::chrono::milliseconds(100));
                else m_wake.wait(lock, [&] { return m_stop || !m_queue.empty(); });
            }
            if (m_stop) break;
            if (!m_queue.empty()) {
                next = std::move(m_queue.front());
                m_queue.pop_front();
            }
        }
        if (next) next();
        else idle();
    }
    m_tether.reset();
}

}  // namespace relume::capture
