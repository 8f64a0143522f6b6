#pragma once
// The basis models' normal equations built on the GPU (compute shader
// shaders/accumulate_basis.comp): the twin of samples::NormalEquations::rebuild, the same
// samples in the same order summed in double precision, the basis evaluated by the renderers'
// shader functions (shaders/reflectance.glsl). Vertices go through in chunks sized to a memory
// budget and the driver's storage-block limit, as the moments' (samples/gpu_moments.h). Adding
// one photo afterwards stays on the CPU (NormalEquations::add: one photo's samples).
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

    std::size_t lastChunks() const { return m_lastChunks; }

private:
    GpuNormalEquations(gpu::Context& context, gpu::ComputeProgram program)
        : m_context(&context), m_program(std::move(program)) {}
    gpu::Context* m_context;
    gpu::ComputeProgram m_program;
    std::size_t m_lastChunks = 0;
};

}  // namespace relume::samples
