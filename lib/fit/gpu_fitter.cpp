#include "fit/gpu_fitter.h"

#include <algorithm>

#include "gpu/chunk_plan.h"
#include "gpu/shaders.h"

namespace relume::fit {
namespace {

struct ChunkBuffers {
    gpu::Buffer moments{gpu::NoCreate}, counts{gpu::NoCreate}, coefficients{gpu::NoCreate}, degrees{gpu::NoCreate};
};

Expected<ChunkBuffers> allocate(std::size_t vertices) {
    ChunkBuffers b;
    auto moments = gpu::Buffer::create(vertices * 19 * sizeof(double));
    if (!moments) return std::unexpected(moments.error());
    auto counts = gpu::Buffer::create(vertices * sizeof(std::uint32_t));
    if (!counts) return std::unexpected(counts.error());
    auto coefficients = gpu::Buffer::create(vertices * 12 * sizeof(float));
    if (!coefficients) return std::unexpected(coefficients.error());
    auto degrees = gpu::Buffer::create(vertices * sizeof(std::int32_t));
    if (!degrees) return std::unexpected(degrees.error());
    b.moments = std::move(*moments);
    b.counts = std::move(*counts);
    b.coefficients = std::move(*coefficients);
    b.degrees = std::move(*degrees);
    return b;
}

}  // namespace

Expected<GpuFitter> GpuFitter::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto program = gpu::loadComputeProgram("fit_moments.comp");
    if (!program) return std::unexpected(program.error());
    return GpuFitter(context, std::move(*program));
}

Status GpuFitter::fit(const samples::Moments& moments, const FitOptions& options, FitResult& out,
                      const GpuFitOptions& gpuOptions, const Job& job) {
    if (auto st = m_context->makeCurrent(); !st) return st;
    static_assert(sizeof(samples::VertexMoments) == 19 * sizeof(double), "moments upload as 19 packed doubles");
    const std::size_t n = moments.vertexCount();
    out.resize(moments.model(), n);
    if (n == 0) return {};

    std::size_t chunk = gpu::chunkVertices(m_context->info(), gpuOptions.memoryBudget, n, kGpuFitBytesPerVertex,
                                           19 * sizeof(double));

    // Allocate once for the chunk size, halving it while the driver runs out of memory.
    Expected<ChunkBuffers> buffers = allocate(chunk);
    while (!buffers && chunk > 4096) {
        chunk /= 2;
        buffers = allocate(chunk);
    }
    if (!buffers)
        return fail(ErrorCode::GpuMemory, "the GPU fit cannot allocate its buffers even for " + std::to_string(chunk) + " vertices (" +
                    buffers.error().message + "); a smaller GPU memory budget processes it in chunks, or the CPU does it");

    m_program.set("uMinSpread1", options.minSpread[0]);
    m_program.set("uMinSpread2", options.minSpread[1]);
    m_program.set("uMinSpread3", options.minSpread[2]);
    m_program.set("uRidge", options.ridge);
    m_program.set("uMinPivot", options.minPivot);
    m_program.set("uMaxDegree", options.maxDegree);
    m_residentCoefficients = gpu::Buffer(gpu::NoCreate);
    m_residentDegrees = gpu::Buffer(gpu::NoCreate);
    if (gpuOptions.resident) {
        auto c = gpu::Buffer::create(n * 12 * sizeof(float));
        auto d = gpu::Buffer::create(n * sizeof(std::int32_t));
        if (!c || !d)
            return fail(ErrorCode::GpuMemory, "the GPU fit cannot keep its results on the GPU (" + (!c ? c.error() : d.error()).message +
                        "); a smaller GPU memory budget processes it in chunks, or the CPU does it");
        m_residentCoefficients = std::move(*c);
        m_residentDegrees = std::move(*d);
    }
    std::vector<std::int32_t> degrees(chunk);
    std::vector<float> coefficients(chunk * 12);  // the shader's 12 floats a vertex, packed
    m_lastChunk = chunk;
    m_lastChunks = 0;
    for (std::size_t begin = 0; begin < n; begin += chunk) {
        job.checkCancelled();
        job.report(static_cast<double>(begin) / n, "fitting on the GPU");
        const std::size_t count = std::min(chunk, n - begin);
        auto& b = *buffers;
        if (auto st = b.moments.upload(0, count * sizeof(samples::VertexMoments), &moments[begin]); !st) return st;
        if (auto st = b.counts.upload(0, count * sizeof(std::uint32_t), moments.sampleCounts().data() + begin); !st) return st;
        b.moments.bindStorage(0);
        b.counts.bindStorage(1);
        b.coefficients.bindStorage(2);
        b.degrees.bindStorage(3);
        m_program.set("uCount", static_cast<std::uint32_t>(count));
        m_program.dispatch(count);
        if (gpuOptions.resident) {
            if (auto st = m_residentCoefficients.copyFrom(b.coefficients, 0, begin * 12 * sizeof(float), count * 12 * sizeof(float)); !st)
                return st;
            if (auto st = m_residentDegrees.copyFrom(b.degrees, 0, begin * sizeof(std::int32_t), count * sizeof(std::int32_t)); !st)
                return st;
        }
        if (auto st = b.coefficients.download(0, count * 12 * sizeof(float), coefficients.data()); !st) return st;
        if (auto st = b.degrees.download(0, count * sizeof(std::int32_t), degrees.data()); !st) return st;
        for (std::size_t i = 0; i < count; ++i) {
            const std::size_t v = begin + i;
            const std::int32_t d = degrees[i];
            const std::uint32_t samples = moments.sampleCount(v);
            out.coefficients[v].fill(0.0f);
            std::copy_n(&coefficients[i * 12], 12, out.coefficients[v].begin());
            out.degree[v] = static_cast<std::uint8_t>(std::max(d, 0));
            out.sampleCount[v] = static_cast<std::uint16_t>(std::min<std::uint32_t>(samples, 65535));
            out.state[v] = vertexState(d, options.maxDegree);
        }
        ++m_lastChunks;
    }
    job.report(1.0, "fitting on the GPU");
    return {};
}

ResidentFit GpuFitter::residentFit() const {
    if (m_residentCoefficients.empty()) return {};
    return {&m_residentCoefficients, &m_residentDegrees, 12};
}

}  // namespace relume::fit
