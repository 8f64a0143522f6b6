#include "samples/gpu_moments.h"

#include <algorithm>

#include "gpu/chunk_plan.h"
#include "gpu/shaders.h"
#include "samples/gpu_chunk.h"

namespace relume::samples {
namespace {

// Bytes a chunk needs per vertex: mesh, moments and counts, and every photo's bit index, rank and
// (at most) one sample.
std::size_t bytesPerVertex(std::size_t photos) {
    return 6 * sizeof(float) + sizeof(VertexMoments) + sizeof(std::uint32_t) + photos * (6 + 1);
}

}  // namespace

Expected<GpuMoments> GpuMoments::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto program = gpu::loadComputeProgram("accumulate_moments.comp");
    if (!program) return std::unexpected(program.error());
    return GpuMoments(context, std::move(*program));
}

Status GpuMoments::build(model::ReflectanceModel model, const model::Mesh& mesh, const SampleStore& store,
                         Moments& out, const GpuMomentsOptions& options, const Job& job) {
    out.resize(model, mesh.vertexCount());
    return accumulate(mesh, accumulationInput(store), false, 1.0, out, options, job);
}

Status GpuMoments::add(const model::Mesh& mesh, const PhotoSamples& photo, double sign, Moments& moments,
                       const GpuMomentsOptions& options, const Job& job) {
    if (moments.vertexCount() != mesh.vertexCount() || photo.vertexCount() != mesh.vertexCount())
        return fail("internal: the moments, the photo's samples and the mesh differ in their vertex count");
    if (sign != 1.0 && sign != -1.0) return fail("internal: a photo is added with sign +1 or taken out with -1");
    return accumulate(mesh, accumulationInput(photo), true, sign, moments, options, job);
}

Status GpuMoments::accumulate(const model::Mesh& mesh, const GpuAccumulationInput& input, bool addTo, double sign,
                              Moments& out, const GpuMomentsOptions& options, const Job& job) {
    if (auto st = m_context->makeCurrent(); !st) return st;
    const std::size_t n = mesh.vertexCount();
    m_lastChunks = 0;
    if (n == 0) return {};
    const std::size_t photoCount = input.photos.size();
    const auto& info = m_context->info();
    // The largest buffers: the samples and the moments.
    std::size_t chunk = gpu::chunkVertices(info, options.memoryBudget, n, bytesPerVertex(photoCount),
                                           std::max<std::size_t>(6 * photoCount, sizeof(VertexMoments)));
    m_lastChunk = chunk;

    auto centerBuffer = gpu::uploadBuffer(input.centers.data(), input.centers.size() * sizeof(float));
    if (!centerBuffer) return std::unexpected(centerBuffer.error());
    m_program.set("uPhotoCount", static_cast<std::uint32_t>(photoCount));
    m_program.set("uCosine", out.model() == model::ReflectanceModel::CosCubic ? 1 : 0);
    m_program.set("uAdd", addTo ? 1 : 0);
    m_program.set("uSign", sign);

    GpuChunkSamples chunkSamples;
    const char* stage = addTo ? "adding a photo's moments on the GPU" : "accumulating moments on the GPU";
    for (std::size_t begin = 0; begin < n;) {
        job.checkCancelled();
        job.report(static_cast<double>(begin) / n, stage);
        const std::size_t count = std::min(chunk, n - begin);
        gatherChunkSamples(input.photos, input.groupOf, begin, count, chunkSamples);
        auto positions = gpu::uploadBuffer(mesh.positions.data() + begin, count * sizeof(model::Vec3f));
        auto normals = gpu::uploadBuffer(mesh.normals.data() + begin, count * sizeof(model::Vec3f));
        auto samples = uploadChunkSamples(chunkSamples);
        auto moments = chunkSums(addTo, out.data() + begin, count * sizeof(VertexMoments));
        auto counts = chunkSums(addTo, out.countData() + begin, count * sizeof(std::uint32_t));
        const Error* refused = nullptr;
        for (const Error* e : {errorOf(positions), errorOf(normals), errorOf(samples), errorOf(moments), errorOf(counts)})
            if (e) refused = e;
        if (refused) {
            // The driver ran out of memory: the same vertices again in chunks half as large.
            if (auto st = halveChunk(chunk, "the GPU moments", refused->message); !st) return st;
            m_lastChunk = chunk;
            continue;
        }
        positions->bindStorage(0);
        normals->bindStorage(1);
        samples->bind(2);
        centerBuffer->bindStorage(6);
        moments->bindStorage(7);
        counts->bindStorage(8);
        m_program.set("uCount", static_cast<std::uint32_t>(count));
        m_program.dispatch(count);
        if (auto st = moments->download(0, count * sizeof(VertexMoments), out.data() + begin); !st) return st;
        if (auto st = counts->download(0, count * sizeof(std::uint32_t), out.countData() + begin); !st) return st;
        ++m_lastChunks;
        begin += count;
    }
    job.report(1.0, stage);
    return {};
}

}  // namespace relume::samples
