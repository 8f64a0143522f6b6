#pragma once
// The moments on the GPU (compute shader shaders/accumulate_moments.comp): the twin of
// samples::Moments::rebuild, summing the same samples in the same order in double precision.
// Vertices go through in chunks (multiples of 64, so whole words of every photo's bit index)
// sized to a memory budget and to the driver's storage-block limit; each chunk uploads its part
// of the mesh and of every photo's samples, then the sums come back into a Moments object.
//
// Adding one photo (the session's ingest after each photo) is the twin of Moments::add: each
// chunk's moments go up with that photo's samples, the shader adds them in place and they come
// back. The moments stay on the CPU between photos because propagation lends and withdraws
// samples there, and the CPU path must be able to take over at any photo.
#include <cstddef>

#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "samples/moments.h"

namespace relume::samples {

struct GpuAccumulationInput;  // samples/gpu_chunk.h

struct GpuMomentsOptions {
    std::size_t memoryBudget = 0;  // bytes; 0: a quarter of the driver's memory, or 512 MiB
};

class GpuMoments {
public:
    static Expected<GpuMoments> create(gpu::Context& context);

    // out = Moments::build(model, mesh, store) up to rounding. out is unspecified on failure.
    Status build(model::ReflectanceModel model, const model::Mesh& mesh, const SampleStore& store, Moments& out,
                 const GpuMomentsOptions& options = {}, const Job& job = Job::quiet());
    // moments.add(mesh, photo) (sign +1) or moments.subtract(mesh, photo) (−1) up to rounding,
    // for moments of any model this class builds. moments is unspecified on failure: rebuild it.
    Status add(const model::Mesh& mesh, const PhotoSamples& photo, double sign, Moments& moments,
               const GpuMomentsOptions& options = {}, const Job& job = Job::quiet());

    std::size_t lastChunkVertices() const { return m_lastChunk; }
    std::size_t lastChunks() const { return m_lastChunks; }

private:
    // Sums `input`'s samples into out: replacing its moments, or added to them (addTo) with `sign`.
    Status accumulate(const model::Mesh& mesh, const GpuAccumulationInput& input, bool addTo, double sign,
                      Moments& out, const GpuMomentsOptions& options, const Job& job);
    GpuMoments(gpu::Context& context, gpu::ComputeProgram program) : m_context(&context), m_program(std::move(program)) {}
    gpu::Context* m_context;
    gpu::ComputeProgram m_program;
    std::size_t m_lastChunk = 0, m_lastChunks = 0;
};

}  // namespace relume::samples
