#include "fit/gpu_basis_fitter.h"

#include <algorithm>

#include "gpu/chunk_plan.h"
#include "gpu/shaders.h"

namespace relume::fit {
namespace {

struct ChunkBuffers {
    gpu::Buffer rows{gpu::NoCreate}, counts{gpu::NoCreate}, coefficients{gpu::NoCreate}, levels{gpu::NoCreate};
};

Expected<ChunkBuffers> allocate(std::size_t vertices, std::size_t stride, int floats) {
    ChunkBuffers b;
    for (auto [buffer, bytes] : {std::pair{&b.rows, vertices * stride * sizeof(double)},
                                 std::pair{&b.counts, vertices * sizeof(std::uint32_t)},
                                 std::pair{&b.coefficients, vertices * static_cast<std::size_t>(floats) * sizeof(float)},
                                 std::pair{&b.levels, vertices * sizeof(std::int32_t)}}) {
        auto created = gpu::Buffer::create(bytes);
        if (!created) return std::unexpected(created.error());
        *buffer = std::move(*created);
    }
    return b;
}

}  // namespace

Expected<GpuBasisFitter> GpuBasisFitter::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto program = gpu::loadComputeProgram("fit_basis.comp");
    if (!program) return std::unexpected(program.error());
    return GpuBasisFitter(context, std::move(*program));
}

Status GpuBasisFitter::fit(const samples::NormalEquations& eq, const FitOptions& options, FitResult& out,
                           const GpuFitOptions& gpuOptions, const Job& job) {
    if (auto st = m_context->makeCurrent(); !st) return st;
    const model::ModelInfo& info = model::modelInfo(eq.model());
    if (model::isPolynomial(eq.model())) return fail("internal: the polynomial models fit from their moments (GpuFitter)");
    if (info.levels.empty() || info.levels.size() > 5) return fail("internal: the GPU basis fit takes 1 to 5 levels");
    const std::size_t n = eq.vertexCount();
    out.resize(eq.model(), n);
    out.domain = eq.domain();
    out.learned = eq.learnedBasis();
    if (n == 0) return {};
    const int floats = info.floats();
    const std::size_t stride = eq.stride();
    const std::size_t perVertex = stride * sizeof(double) + sizeof(std::uint32_t) + floats * sizeof(float) + sizeof(std::int32_t);

    // The rows buffer is the largest.
    std::size_t chunk = gpu::chunkVertices(m_context->info(), gpuOptions.memoryBudget, n, perVertex, stride * sizeof(double));
    Expected<ChunkBuffers> buffers = allocate(chunk, stride, floats);
    while (!buffers && chunk > 4096) {
        chunk /= 2;
        buffers = allocate(chunk, stride, floats);
    }
    if (!buffers)
        return fail(ErrorCode::GpuMemory, "the GPU fit cannot allocate its buffers even for " + std::to_string(chunk) + " vertices (" +
                    buffers.error().message + "); a smaller GPU memory budget processes it in chunks, or the CPU does it");

    m_program.set("uTerms", info.terms);
    m_program.set("uStride", static_cast<int>(stride));
    m_program.set("uFloats", floats);
    m_program.set("uLuminance", info.luminance ? 1 : 0);
    m_program.set("uFirstLobe", info.firstLobe);
    m_program.set("uLevelCount", static_cast<int>(info.levels.size()));
    const char* levelNames[] = {"uLevel0", "uLevel1", "uLevel2", "uLevel3", "uLevel4"};
    for (std::size_t i = 0; i < 5; ++i) m_program.set(levelNames[i], i < info.levels.size() ? info.levels[i] : 0);
    m_program.set("uBasisRidge", options.basisRidge);
    m_program.set("uLobeRidge", options.lobeRidge);
    m_program.set("uMinPivot", options.basisMinPivot);
    m_program.set("uMaxDegree", options.maxDegree);

    const int top = options.maxDegree == 0 ? 0 : static_cast<int>(info.levels.size()) - 1;
    std::vector<std::int32_t> levels(chunk);
    std::vector<float> coefficients(chunk * static_cast<std::size_t>(floats));
    m_lastChunk = chunk;
    m_lastChunks = 0;
    for (std::size_t begin = 0; begin < n; begin += chunk) {
        job.checkCancelled();
        job.report(static_cast<double>(begin) / n, "fitting on the GPU");
        const std::size_t count = std::min(chunk, n - begin);
        auto& b = *buffers;
        if (auto st = b.rows.upload(0, count * stride * sizeof(double), eq.row(begin)); !st) return st;
        if (auto st = b.counts.upload(0, count * sizeof(std::uint32_t), eq.sampleCounts().data() + begin); !st) return st;
        b.rows.bindStorage(0);
        b.counts.bindStorage(1);
        b.coefficients.bindStorage(2);
        b.levels.bindStorage(3);
        m_program.set("uCount", static_cast<std::uint32_t>(count));
        m_program.dispatch(count);
        if (auto st = b.coefficients.download(0, count * floats * sizeof(float), coefficients.data()); !st) return st;
        if (auto st = b.levels.download(0, count * sizeof(std::int32_t), levels.data()); !st) return st;
        for (std::size_t i = 0; i < count; ++i) {
            VertexFit f;
            std::copy_n(&coefficients[i * static_cast<std::size_t>(floats)], floats, f.coefficients.begin());
            f.degree = levels[i];
            out.store(begin + i, f, eq.sampleCount(begin + i), top);
        }
        ++m_lastChunks;
    }
    job.report(1.0, "fitting on the GPU");
    return {};
}

}  // namespace relume::fit
