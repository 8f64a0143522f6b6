#include "capture/capture_driver.h"

#include <gtest/gtest.h>

namespace relume::test {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

capture::CameraThreadOptions quickCameraOptions() {
    capture::CameraThreadOptions o;
    o.tether.quietMs = 300;
    o.tether.quietAfterCompleteMs = 150;
    o.tether.firstFileTimeoutMs = 3000;
    o.tether.busyFirstDelayMs = 10;
    o.idlePollMs = 50;
    o.redetectMs = 50;
    return o;
}

pipeline::ShotOptions quickShotOptions() {
    pipeline::ShotOptions o;
    o.render = false;
    o.suggest = false;
    return o;
}

CaptureDriver::CaptureDriver(pipeline::Session& session, std::unique_ptr<capture::CameraDriver> driver, int view,
                             pipeline::ShotOptions shotOptions, capture::CameraThreadOptions cameraOptions)
    : m_session(session) {
    pipeline::RunOutput out;
    out.shot = [this](const pipeline::ShotReport& r) { m_log.shots.push_back(r); };
    out.skipped = [this](int, const std::string& note) { m_log.skipped.push_back(note); };
    out.notRegistered = [this](const capture::StagedFile& f, const Error& e) {
        m_log.notRegistered.push_back(f.originalName + ": " + e.message);
    };
    m_run = std::make_unique<pipeline::CaptureRun>(session, shotOptions, out);
    m_camera = std::make_unique<capture::CameraThread>(std::move(driver), session.folder(), view,
                                                       [this](const capture::CaptureEvent& e) { m_inbox.push(e); },
                                                       cameraOptions);
}

CaptureDriver::~CaptureDriver() { m_camera.reset(); }

void CaptureDriver::handle(const capture::CaptureEvent& e) {
    m_log.events.push_back(e);
    if (const auto* c = std::get_if<capture::CameraConnected>(&e)) {
        m_log.connected = true;
        m_log.targetNote = c->targetNote;
        if (c->reconnected) ++m_log.reconnected;
    } else if (const auto* f = std::get_if<capture::ConnectFailed>(&e)) {
        m_log.connectError = f->error;
    } else if (std::get_if<capture::CameraLost>(&e)) {
        m_log.connected = false;
        ++m_log.lost;
    } else if (const auto* a = std::get_if<capture::FileArrived>(&e)) {
        if (!a->outcome.staged) m_log.fileErrors.push_back(a->outcome.staged.error());
    } else if (const auto* s = std::get_if<capture::ShotFinished>(&e)) {
        if (s->shot > 0) ++m_finished;
        if (!s->status) m_log.shotErrors.push_back(s->status.error());
    }
    m_run->handle(e);
}

bool CaptureDriver::pumpUntil(const std::function<bool()>& done, std::chrono::milliseconds limit) {
    const auto end = Clock::now() + limit;
    while (!done()) {
        if (Clock::now() > end) return false;
        for (const auto& e : m_inbox.take(20ms)) handle(e);
    }
    return true;
}

void CaptureDriver::pump(std::chrono::milliseconds duration) {
    pumpUntil([] { return false; }, duration);
}

bool CaptureDriver::connect(const std::string& wanted) {
    m_camera->connect(wanted);
    pumpUntil([&] { return m_log.connected || m_log.connectError; }, 10s);
    return m_log.connected;
}

void CaptureDriver::shoot(std::chrono::milliseconds reconnectWait) {
    const int target = m_finished + 1;
    m_camera->shoot();
    EXPECT_TRUE(pumpUntil([&] { return m_finished >= target; }, 30s)) << "the shot never finished";
    if (!m_log.connected) pumpUntil([&] { return m_log.connected; }, reconnectWait);
}

}  // namespace relume::test
