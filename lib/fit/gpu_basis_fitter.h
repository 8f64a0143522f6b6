#pragma once
// The basis models' per-vertex fit on the GPU (compute shader shaders/fit_basis.comp): the twin
// of fit::fitVertices for normal equations (fit/basis_fitter.h), the same levels, ridge and pivot
// test in double precision, so results agree with the CPU to rounding. The equations stream
// through in vertex chunks sized to a memory budget (GpuFitOptions::memoryBudget); an allocation
// the driver refuses is retried with chunks half as large.
#include "base/error.h"
#include "base/job.h"
#include "fit/fitter.h"
#include "fit/gpu_fitter.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "samples/normal_equations.h"

namespace relume::fit {

class GpuBasisFitter {
public:
    // Compiles the shader; the context must be current. Fails with the driver's log.
    static Expected<GpuBasisFitter> create(gpu::Context& context);

    // Fits every vertex of `equations` into `out` (its storage reused). Nothing else changes on
    // failure; out is then unspecified.
    Status fit(const samples::NormalEquations& equations, const FitOptions& options, FitResult& out,
               const GpuFitOptions& gpuOptions = {}, const Job& job = Job::quiet());

    std::size_t lastChunkVertices() const { return m_lastChunk; }
    std::size_t lastChunks() const { return m_lastChunks; }

private:
    GpuBasisFitter(gpu::Context& context, gpu::ComputeProgram program)
        : m_context(&context), m_program(std::move(program)) {}

    gpu::Context* m_context;
    gpu::ComputeProgram m_program;
    std::size_t m_lastChunk = 0, m_lastChunks = 0;
};

}  // namespace relume::fit
