#pragma once
// The engine's side of a capture: the camera thread's files become project photos. Every staged
// file is registered (journalled) the moment its event is handled; a shot's photos are processed
// (light, projection, refit, render, suggestion) once the shot has brought all its files, so that
// of a RAW+JPEG pair the RAW is fitted and the JPEG kept beside it, skipped (the JPEG is fitted
// instead when the RAW cannot be). Runs on the thread
// that owns the Session; events reach it through an Inbox.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <vector>

#include "capture/camera_thread.h"
#include "pipeline/shot_processor.h"

namespace relume::pipeline {

// Events from the camera thread to the engine's thread.
class Inbox {
public:
    void push(capture::CaptureEvent e);  // any thread
    // The events waiting, after waiting up to `wait` for the first.
    std::vector<capture::CaptureEvent> take(std::chrono::milliseconds wait);

private:
    std::mutex m_mutex;
    std::condition_variable m_ready;
    std::deque<capture::CaptureEvent> m_events;
};

// What a client shows, besides the events themselves.
struct RunOutput {
    std::function<void(const ShotReport&)> shot;                    // one processed photo
    std::function<void(const capture::StagedFile&, const Error&)> notRegistered;  // a staged file the project refused
    std::function<void(int photo, const std::string& note)> skipped;     // the JPEG of a RAW+JPEG pair
};

class CaptureRun {
public:
    CaptureRun(Session& session, ShotOptions options, RunOutput output);

    // Registers what a crash left complete in incoming/ (staging.h) and drops the partial files.
    capture::Recovery recover();
    // Handles one event from the camera thread (or the watch folder's own capture::FileArrived and capture::ShotFinished).
    void handle(const capture::CaptureEvent& e, const Job& job = Job::quiet());
    // Photos registered and processed in this run.
    int registered() const { return m_registered; }
    int processed() const { return m_processed; }
    ShotProcessor& processor() { return m_processor; }

private:
    void processShot(int shot, const Job& job);
    // Processes one photo and hands its report to the client.
    ShotReport report(int id, const Job& job);

    Session& m_session;
    ShotProcessor m_processor;
    RunOutput m_output;
    std::map<int, std::vector<int>> m_waiting;  // shot → its registered photos, until the shot is finished
    struct Arrival {
        double downloadSeconds = 0, registerSeconds = 0;
        std::uint64_t bytes = 0;
    };
    std::map<int, Arrival> m_arrivals;  // by photo id
    Expected<int> registerStaged(const capture::StagedFile& f, int shot);
    // Whether the view already holds this file (same name, same bytes).
    bool alreadyRegistered(const capture::StagedFile& f) const;
    int m_registered = 0, m_processed = 0;
};

// Whether the file name is a camera RAW (by extension).
bool isRawName(const std::string& name);

}  // namespace relume::pipeline
