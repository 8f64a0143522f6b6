#pragma once
// The fitted model on the GPU, for a viewer that draws it from another context of the worker's
// share group (gpu::Context::createShared) on its own thread, without a copy through the CPU
// (session.h "Threads"). Each model snapshot of a GPU session with resident fits owns one: a copy
// of the fit's coefficients and degrees made on the worker, and a fence that says when the copy
// is done. The buffers live as long as any snapshot holds them; the worker deletes them later,
// on its own thread (GpuGraveyard), since GL objects must be deleted where a context of their
// share group is current.
#include <memory>
#include <mutex>
#include <vector>

#include "fit/gpu_fitter.h"
#include "gpu/gl_objects.h"

namespace relume::pipeline {

struct GpuModel {
    gpu::Buffer coefficients{gpu::NoCreate};  // 12 floats a vertex: r0..r3 g0..g3 b0..b3
    gpu::Buffer degrees{gpu::NoCreate};       // an int a vertex: the degree fitted, −1 without samples
    gpu::Fence ready{gpu::NoCreate};          // wait for it (waitOnGpu) before reading the buffers
    std::size_t vertices = 0;
    // What render::GpuRelightRenderer::render reads (its `resident` argument).
    fit::ResidentFit resident() const { return {&coefficients, &degrees, 12}; }
};

// GPU models let go of by their last holder (on any thread), until the worker deletes them.
class GpuGraveyard {
public:
    GpuGraveyard() = default;
    GpuGraveyard(const GpuGraveyard&) = delete;
    GpuGraveyard& operator=(const GpuGraveyard&) = delete;
    // Forgets what is left without deleting it: the contexts may be gone by now.
    ~GpuGraveyard();

    // A shared owner of `model`: when its last holder lets go, the model moves to `graveyard`.
    static std::shared_ptr<const GpuModel> share(const std::shared_ptr<GpuGraveyard>& graveyard, GpuModel model);
    // Deletes the models let go of; on the worker, with its context current.
    void collect();

private:
    std::mutex m_mutex;
    std::vector<GpuModel> m_dead;
};

// A copy of the fitter's resident results (its last fit, made with GpuFitOptions::resident) as a
// GpuModel, fenced; on the worker, with its context current.
Expected<GpuModel> copyResidentFit(const fit::ResidentFit& resident, std::size_t vertices);

}  // namespace relume::pipeline
