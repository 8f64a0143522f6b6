#pragma once
// The basis models' normal equations built on the GPU (compute shader
// shaders/accumulate_basis.comp): the twin of samples::NormalEquations::rebuild, the same
// samples in the same order summed in double precision, the basis evaluated by the renderers'
// shader functions (shaders/reflectance.glsl). Vertices go through in chunks sized to a memory
// budget and the driver's storage-block limit, as the moments' (samples/gpu_moments.h). Adding
// one photo (NormalEquations::add) runs the same shader on that photo's samples alone, into the
// rows that go up and come back chunk by chunk.
#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "samples/gpu_moments.h"
#include "samples/normal_equations.h"

namespace relume::samples {

class GpuNormalEquations {
public:
    static Expected<GpuNormalEquations> create(gpu::Context& context);

    // out = NormalEquations::rebuild(model, domain, mesh, store) up to rounding; the learned
    // model's basis is learned on the CPU first (NormalEquations::basisFor) unless given.
    Status build(model::ReflectanceModel model, model::FitDomain domain, const model::Mesh& mesh,
                 const SampleStore& store, NormalEquations& out, const GpuMomentsOptions& options = {},
                 const Job& job = Job::quiet(), std::shared_ptr<const model::LearnedBasis> learned = nullptr);

    // equations.add(mesh, photo) (sign +1) or equations.subtract(mesh, photo) (−1) up to
    // rounding, with the equations' own model, domain and learned basis. equations is unspecified
    // on failure: rebuild them.
    Status add(const model::Mesh& mesh, const PhotoSamples& photo, double sign, NormalEquations& equations,
               const GpuMomentsOptions& options = {}, const Job& job = Job::quiet());

    std::size_t lastChunks() const { return m_lastChunks; }

private:
    // Sums `input`'s samples into out's rows: replacing them, or added to them (addTo) with `sign`.
    Status accumulate(const model::Mesh& mesh, const GpuAccumulationInput& input, bool addTo, double sign,
                      NormalEquations& out, const GpuMomentsOptions& options, const Job& job);
    GpuNormalEquations(gpu::Context& context, gpu::ComputeProgram program)
        : m_context(&context), m_program(std::move(program)) {}
    gpu::Context* m_context;
    gpu::ComputeProgram m_program;
    std::size_t m_lastChunks = 0;
};

}  // namespace relume::samples
