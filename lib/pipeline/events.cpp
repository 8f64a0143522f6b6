#include "pipeline/events.h"

namespace relume::pipeline {

const char* eventName(const Event& e) {
    struct Names {
        const char* operator()(const PhotosAdded&) const { return "photos-added"; }
        const char* operator()(const PhotosRemoved&) const { return "photos-removed"; }
        const char* operator()(const PhotoRoleChanged&) const { return "photo-role"; }
        const char* operator()(const PhotoStatusChanged&) const { return "photo-status"; }
        const char* operator()(const LightChanged&) const { return "light"; }
        const char* operator()(const ViewAdded&) const { return "view-added"; }
        const char* operator()(const ViewChanged&) const { return "view-changed"; }
        const char* operator()(const ViewRemoved&) const { return "view-removed"; }
        const char* operator()(const ColorCalibrated&) const { return "colour"; }
        const char* operator()(const SettingsChanged&) const { return "settings"; }
        const char* operator()(const SamplesUpdated&) const { return "samples"; }
        const char* operator()(const ModelRefitted&) const { return "model"; }
        const char* operator()(const CoverageChanged&) const { return "coverage"; }
        const char* operator()(const Progress&) const { return "progress"; }
        const char* operator()(const Notice&) const { return "notice"; }
        const char* operator()(const ProjectCommitted&) const { return "committed"; }
    };
    return std::visit(Names{}, e);
}

void EventQueue::push(const Event& e) {
    {
        std::lock_guard lock(m_mutex);
        m_events.push_back(e);
    }
    m_ready.notify_one();
}

std::optional<Event> EventQueue::pop(std::chrono::milliseconds timeout) {
    std::unique_lock lock(m_mutex);
    if (!m_ready.wait_for(lock, timeout, [&] { return !m_events.empty() || m_closed; })) return std::nullopt;
    if (m_events.empty()) return std::nullopt;
    Event e = std::move(m_events.front());
    m_events.pop_front();
    return e;
}

void EventQueue::close() {
    {
        std::lock_guard lock(m_mutex);
        m_closed = true;
    }
    m_ready.notify_all();
}

bool EventQueue::drained() const {
    std::lock_guard lock(m_mutex);
    return m_closed && m_events.empty();
}

bool EventQueue::closed() const {
    std::lock_guard lock(m_mutex);
    return m_closed;
}

}  // namespace relume::pipeline
