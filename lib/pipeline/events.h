#pragma once
// What a Session tells its clients, in the order it happens (session.h, "Threads").
//
// Every change a client shows is one event: photos added or removed, a photo's role or status,
// a light found, doubtful or set by hand, a view added, aligned or removed, a colour correction,
// the samples brought up to date, the model refitted, coverage measured, progress of long work and
// notices. Events are delivered on the thread that runs the Session (its worker), synchronously,
// to each subscriber in subscription order; a subscriber that draws posts them to its own thread
// (EventQueue does that for plain threads, a queued signal for Qt).
#include <condition_variable>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "base/error.h"
#include "model/project.h"

namespace relume::pipeline {

struct PhotosAdded {
    int view = 0;
    std::vector<int> photos;  // ids, in the order they were added
};
struct PhotosRemoved {
    std::vector<int> photos;
};
struct PhotoRoleChanged {
    int photo = 0;
    model::PhotoRole role = model::PhotoRole::Fit;
};
// The photo's projection state (projected, or failed with a reason in the project).
struct PhotoStatusChanged {
    int photo = 0;
    model::PhotoStatus status = model::PhotoStatus::New;
    std::string message;
};
// A light found on the spheres (ok or doubtful), failed to be found, set by hand, read from an .lp
// or cleared; `light` is in the view's frame (lp convention), absent when cleared or failed.
struct LightChanged {
    int photo = 0;
    model::LightSource source = model::LightSource::None;
    model::LightStatus status = model::LightStatus::Ok;
    std::optional<Eigen::Vector3d> light;
    double confidence = 0;
};
struct ViewAdded {
    int view = 0;
    std::string name;
};
// The view's camera changed (an alignment accepted, a camera imported) or its spheres did.
struct ViewChanged {
    int view = 0;
    std::string what;  // "camera" | "spheres"
};
struct ViewRemoved {
    int view = 0;  // its index before removal: later views moved down by one
    std::string name;
};
struct ColorCalibrated {
    int view = 0;
    bool cleared = false;
    double deltaEBefore = 0, deltaEAfter = 0;
};
struct SettingsChanged {};
struct SamplesUpdated {
    std::size_t photos = 0, samples = 0;
};
// A new model snapshot is published (Snapshots::model).
struct ModelRefitted {
    std::uint64_t version = 0;
    double seconds = 0;
    std::size_t fitted = 0, underDetermined = 0, unobserved = 0;
};
struct CoverageChanged {
    int view = 0;
    std::size_t visible = 0, fitted = 0;
    double p90GapDeg = 0;
    bool enough = false;
};
struct Progress {
    std::string stage;
    double fraction = 0;
    bool cancellable = false;
};
enum class Severity { Info, Warning, Error };
struct Notice {
    Severity severity = Severity::Info;
    std::string text;
    ErrorSubject subject;  // the photo, view or file it concerns
};
// The project was changed by a command, an undo or a redo (after its own events); a new project
// snapshot is published with this version.
struct ProjectCommitted {
    std::uint64_t version = 0;
    std::string command;  // the journal's name for it ("photo remove", "undo", ...)
    std::int64_t journalSeq = 0;  // its journal entry, 0 when not journaled (a read-only session)
};

using Event = std::variant<PhotosAdded, PhotosRemoved, PhotoRoleChanged, PhotoStatusChanged, LightChanged, ViewAdded,
                           ViewChanged, ViewRemoved, ColorCalibrated, SettingsChanged, SamplesUpdated, ModelRefitted,
                           CoverageChanged, Progress, Notice, ProjectCommitted>;

// A short name of the event's kind ("photos-added"), for logs and tests.
const char* eventName(const Event& e);

using EventHandler = std::function<void(const Event&)>;

// A thread-safe queue of events: subscribe push() on the Session's thread, pop() on another.
class EventQueue {
public:
    void push(const Event& e);
    // The oldest event, waiting up to `timeout` for one; nullopt when none came.
    std::optional<Event> pop(std::chrono::milliseconds timeout);
    // Marks the stream finished: pop() returns nullopt at once when empty.
    void close();
    bool closed() const;
    // Closed and every event popped: nothing more will come.
    bool drained() const;

private:
    mutable std::mutex m_mutex;
    std::condition_variable m_ready;
    std::deque<Event> m_events;
    bool m_closed = false;
};

}  // namespace relume::pipeline
