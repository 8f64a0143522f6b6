#pragma once
// The per-vertex fit on the GPU (compute shader shaders/fit_moments.comp): the twin of
// fit::fitVertices, same degree rules, same double-precision arithmetic, so results agree with the
// CPU to rounding. Moments stream through in vertex chunks sized to a memory budget, so meshes of
// any size fit; an allocation the driver refuses is retried with chunks half as large.
#include <cstddef>

#include "base/error.h"
#include "base/job.h"
#include "fit/fitter.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"

namespace relume::fit {

struct GpuFitOptions {
    // GPU memory the fit may hold at once, bytes; 0: a quarter of what the driver reports, or
    // 512 MiB when it reports nothing (`--gpu-memory-budget`).
    std::size_t memoryBudget = 0;
    // Keep every vertex's coefficients and degree on the GPU after the fit (residentCoefficients),
    // for a GPU renderer that reads them directly: 16 more bytes a vertex held between fits.
    bool resident = false;
};

// The fit's results left on the GPU (GpuFitOptions::resident): per vertex 12 floats (the
// polynomial's r0..r3 g0..g3 b0..b3) and the degree as an int (−1: no sample).
struct ResidentFit {
    const gpu::Buffer* coefficients = nullptr;
    const gpu::Buffer* degrees = nullptr;
    int floatsPerVertex = 12;
};

// The GPU bytes a chunk of `vertices` takes (moments, counts, coefficients, degrees).
constexpr std::size_t kGpuFitBytesPerVertex = 19 * sizeof(double) + sizeof(std::uint32_t) + 12 * sizeof(float) + sizeof(std::int32_t);

class GpuFitter {
public:
    // Compiles the shader; the context must be current. Fails with the driver's log.
    static Expected<GpuFitter> create(gpu::Context& context);

    // Fits every vertex of the moments into `out` (its storage reused). Nothing else changes on
    // failure; out is then unspecified.
    Status fit(const samples::Moments& moments, const FitOptions& options, FitResult& out,
               const GpuFitOptions& gpuOptions = {}, const Job& job = Job::quiet());

    std::size_t lastChunkVertices() const { return m_lastChunk; }
    std::size_t lastChunks() const { return m_lastChunks; }
    // The last fit's results on the GPU, when it ran with `resident`; empty otherwise.
    ResidentFit residentFit() const;

private:
    explicit GpuFitter(gpu::Context& context, gpu::ComputeProgram program)
        : m_context(&context), m_program(std::move(program)) {}

    gpu::Context* m_context;
    gpu::ComputeProgram m_program;
    std::size_t m_lastChunk = 0, m_lastChunks = 0;
    gpu::Buffer m_residentCoefficients{gpu::NoCreate}, m_residentDegrees{gpu::NoCreate};
};

}  // namespace relume::fit
