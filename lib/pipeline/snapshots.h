#pragma once
// Immutable views of a Session's state for other threads (session.h, "Threads").
//
// The Session's worker publishes a new project snapshot after every committed change and a new
// model snapshot after every fit; a reader on any thread takes the latest with project() or
// model() and keeps it as long as it likes: what it holds never changes, and a newer snapshot
// replaces the board's pointer, not the object. Versions count up from 1 per session.
#include <cstdint>
#include <memory>
#include <mutex>

#include "fit/fitter.h"
#include "pipeline/gpu_model.h"
#include "model/project.h"

namespace relume::pipeline {

struct ProjectSnapshot {
    std::uint64_t version = 0;
    model::Project project;
};

struct ModelSnapshot {
    std::uint64_t version = 0;
    std::uint64_t projectVersion = 0;  // the project snapshot it was fitted from
    double seconds = 0;                // wall time of the fit that made it
    fit::FitResult fit;                // coefficients, states, degrees
    // The same coefficients on the GPU, in the worker context's share group (gpu_model.h): set
    // when the session fits a polynomial model on the GPU with resident results; null otherwise.
    std::shared_ptr<const GpuModel> gpu;
};

class Snapshots {
public:
    std::shared_ptr<const ProjectSnapshot> project() const;
    // Null until the first fit.
    std::shared_ptr<const ModelSnapshot> model() const;

    // The Session's side: a copy of the project becomes the newest snapshot; returns its version.
    std::uint64_t publishProject(const model::Project& project);
    std::uint64_t publishModel(fit::FitResult fit, double seconds, std::shared_ptr<const GpuModel> gpu = nullptr);

private:
    mutable std::mutex m_mutex;  // guards the two pointers, never held while copying state
    std::shared_ptr<const ProjectSnapshot> m_project;
    std::shared_ptr<const ModelSnapshot> m_model;
};

}  // namespace relume::pipeline
