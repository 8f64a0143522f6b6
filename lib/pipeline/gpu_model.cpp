#include "pipeline/gpu_model.h"

namespace relume::pipeline {

GpuGraveyard::~GpuGraveyard() {
    for (auto& m : m_dead) {
        m.coefficients.release();
        m.degrees.release();
        m.ready.release();
    }
}

std::shared_ptr<const GpuModel> GpuGraveyard::share(const std::shared_ptr<GpuGraveyard>& graveyard, GpuModel model) {
    std::weak_ptr<GpuGraveyard> weak = graveyard;
    return std::shared_ptr<const GpuModel>(new GpuModel(std::move(model)), [weak](const GpuModel* m) {
        std::unique_ptr<GpuModel> owned(const_cast<GpuModel*>(m));
        if (auto g = weak.lock()) {
            std::lock_guard lock(g->m_mutex);
            g->m_dead.push_back(std::move(*owned));
            return;
        }
        // The session and its contexts are gone, their objects with them.
        owned->coefficients.release();
        owned->degrees.release();
        owned->ready.release();
    });
}

void GpuGraveyard::collect() {
    std::vector<GpuModel> dead;
    {
        std::lock_guard lock(m_mutex);
        dead.swap(m_dead);
    }
    // Destroyed here, outside the lock: the GL deletes run on this (the worker's) thread.
}

Expected<GpuModel> copyResidentFit(const fit::ResidentFit& resident, std::size_t vertices) {
    if (!resident.coefficients || !resident.degrees) return fail("internal: no resident fit to copy");
    GpuModel m;
    m.vertices = vertices;
    auto c = gpu::Buffer::create(resident.coefficients->size());
    if (!c) return std::unexpected(c.error());
    auto d = gpu::Buffer::create(resident.degrees->size());
    if (!d) return std::unexpected(d.error());
    if (auto st = c->copyFrom(*resident.coefficients, 0, 0, resident.coefficients->size()); !st) return std::unexpected(st.error());
    if (auto st = d->copyFrom(*resident.degrees, 0, 0, resident.degrees->size()); !st) return std::unexpected(st.error());
    auto fence = gpu::Fence::insert();
    if (!fence) return std::unexpected(fence.error());
    m.coefficients = std::move(*c);
    m.degrees = std::move(*d);
    m.ready = std::move(*fence);
    return m;
}

}  // namespace relume::pipeline
