#pragma once
// The moments on the GPU (compute shader shaders/accumulate_moments.comp): the twin of
// samples::Moments::rebuild, summing the same samples in the same order in double precision.
// Vertices go through in chunks (multiples of 64, so whole words of every photo's bit index)
// sized to a memory budget and to the driver's storage-block limit; each chunk uploads its part
// of the mesh and of every photo's samples, then the sums come back into a Moments object.
#include <cstddef>

#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "samples/moments.h"

namespace relume::samples {

struct GpuMomentsOptions {
    std::size_t memoryBudget = 0;  // bytes; 0: a quarter of the driver's memory, or 512 MiB
};

class GpuMoments {
public:
    static Expected<GpuMoments> create(gpu::Context& context);

    // out = Moments::build(model, mesh, store) up to rounding. out is unspecified on failure.
    Status build(model::ReflectanceModel model, const model::Mesh& mesh, const SampleStore& store, Moments& out,
                 const GpuMomentsOptions& options = {}, const Job& job = Job::quiet());

    std::size_t lastChunkVertices() const { return m_lastChunk; }
    std::size_t lastChunks() const { return m_lastChunks; }

private:
    GpuMoments(gpu::Context& context, gpu::ComputeProgram program) : m_context(&context), m_program(std::move(program)) {}
    gpu::Context* m_context;
    gpu::ComputeProgram m_program;
    std::size_t m_lastChunk = 0, m_lastChunks = 0;
};

}  // namespace relume::samples
