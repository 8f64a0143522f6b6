#include "pipeline/snapshots.h"

namespace relume::pipeline {

std::shared_ptr<const ProjectSnapshot> Snapshots::project() const {
    std::lock_guard lock(m_mutex);
    return m_project;
}

std::shared_ptr<const ModelSnapshot> Snapshots::model() const {
    std::lock_guard lock(m_mutex);
    return m_model;
}

std::uint64_t Snapshots::publishProject(const model::Project& project) {
    auto next = std::make_shared<ProjectSnapshot>();
    next->project = project;  // copied outside the lock: readers never wait for it
    std::lock_guard lock(m_mutex);
    next->version = m_project ? m_project->version + 1 : 1;
    m_project = std::move(next);
    return m_project->version;
}

std::uint64_t Snapshots::publishModel(fit::FitResult fit, double seconds, std::shared_ptr<const GpuModel> gpu) {
    auto next = std::make_shared<ModelSnapshot>();
    next->fit = std::move(fit);
    next->seconds = seconds;
    next->gpu = std::move(gpu);
    std::lock_guard lock(m_mutex);
    next->version = m_model ? m_model->version + 1 : 1;
    next->projectVersion = m_project ? m_project->version : 0;
    m_model = std::move(next);
    return m_model->version;
}

}  // namespace relume::pipeline
