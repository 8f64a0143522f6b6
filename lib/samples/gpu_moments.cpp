#include "samples/gpu_moments.h"

#include <algorithm>

#include "gpu/shaders.h"

namespace relume::samples {
namespace {

struct GpuPhoto {  // std430 layout of `Photo` in the shader
    float light[4];
    std::uint32_t offsets[4];
};

// Bytes a chunk needs per vertex: mesh, moments and counts, and every photo's bit index, rank and
// (at most) one sample.
std::size_t bytesPerVertex(std::size_t photos) {
    return 6 * sizeof(float) + sizeof(VertexMoments) + sizeof(std::uint32_t) + photos * (6 + 1) ;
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
    if (auto st = m_context->makeCurrent(); !st) return st;
    const std::size_t n = mesh.vertexCount();
    out.resize(model, n);
    if (n == 0) return {};
    const auto& photos = store.photos();
    const auto order = accumulationOrder(store);
    std::vector<std::uint32_t> groupOf;
    const auto centerList = cameraCenterGroups(store, groupOf);
    std::vector<float> centers;
    for (const auto& c : centerList) centers.insert(centers.end(), {c.x(), c.y(), c.z(), 0.0f});

    const auto& info = m_context->info();
    const std::size_t budget = options.memoryBudget ? options.memoryBudget : info.defaultMemoryBudget();
    std::size_t chunk = budget / bytesPerVertex(photos.size());
    if (info.maxStorageBlockBytes > 0) {  // the largest buffers: samples and moments
        const auto block = static_cast<std::size_t>(info.maxStorageBlockBytes);
        chunk = std::min(chunk, block / std::max<std::size_t>(6 * photos.size(), 1));
        chunk = std::min(chunk, block / sizeof(VertexMoments));
    }
    chunk = std::max<std::size_t>(64, chunk / 64 * 64);
    chunk = std::min(chunk, (n + 63) / 64 * 64);
    m_lastChunk = chunk;
    m_lastChunks = 0;

    auto centerBuffer = gpu::uploadBuffer(centers.data(), centers.size() * sizeof(float));
    if (!centerBuffer) return std::unexpected(centerBuffer.error());
    m_program.set("uPhotoCount", static_cast<std::uint32_t>(order.size()));
    m_program.set("uCosine", model == model::ReflectanceModel::CosCubic ? 1 : 0);

    std::vector<GpuPhoto> photoTable(order.size());
    std::vector<std::uint64_t> bits;
    std::vector<std::uint32_t> ranks;
    std::vector<std::uint16_t> rgb;
    for (std::size_t begin = 0; begin < n;) {
        job.checkCancelled();
        job.report(static_cast<double>(begin) / n, "accumulating moments on the GPU");
        const std::size_t count = std::min(chunk, n - begin);
        const std::size_t w0 = begin >> 6, w1 = (begin + count + 63) >> 6;
        bits.clear();
        ranks.clear();
        rgb.clear();
        for (std::size_t k = 0; k < order.size(); ++k) {
            const PhotoSamples& ps = photos[order[k]];
            const std::uint32_t first = ps.rank()[w0];
            const std::size_t last = w1 < ps.rank().size() ? ps.rank()[w1] : ps.keptCount();
            GpuPhoto& g = photoTable[k];
            g.light[0] = ps.light().x(), g.light[1] = ps.light().y(), g.light[2] = ps.light().z(), g.light[3] = 0;
            g.offsets[0] = static_cast<std::uint32_t>(bits.size());
            g.offsets[1] = static_cast<std::uint32_t>(ranks.size());
            g.offsets[2] = static_cast<std::uint32_t>(rgb.size());
            g.offsets[3] = groupOf[order[k]];
            bits.insert(bits.end(), ps.bits().begin() + static_cast<std::ptrdiff_t>(w0),
                        ps.bits().begin() + static_cast<std::ptrdiff_t>(std::min(w1, ps.bits().size())));
            for (std::size_t w = w0; w < w1; ++w) ranks.push_back((w < ps.rank().size() ? ps.rank()[w] : first) - first);
            const auto* samples = reinterpret_cast<const std::uint16_t*>(ps.rgb().data());
            rgb.insert(rgb.end(), samples + 3 * first, samples + 3 * last);
        }
        if (rgb.size() % 2) rgb.push_back(0);
        auto positions = gpu::uploadBuffer(mesh.positions.data() + begin, count * sizeof(model::Vec3f));
        auto normals = gpu::uploadBuffer(mesh.normals.data() + begin, count * sizeof(model::Vec3f));
        auto table = gpu::uploadBuffer(photoTable.data(), photoTable.size() * sizeof(GpuPhoto));
        auto bitBuffer = gpu::uploadBuffer(bits.data(), bits.size() * sizeof(std::uint64_t));
        auto rankBuffer = gpu::uploadBuffer(ranks.data(), ranks.size() * sizeof(std::uint32_t));
        auto rgbBuffer = gpu::uploadBuffer(rgb.data(), rgb.size() * sizeof(std::uint16_t));
        auto moments = gpu::Buffer::create(count * sizeof(VertexMoments));
        auto counts = gpu::Buffer::create(count * sizeof(std::uint32_t));
        bool allocated = true;
        std::string why;
        for (auto* b : {&positions, &normals, &table, &bitBuffer, &rankBuffer, &rgbBuffer, &moments, &counts})
            if (!*b) allocated = false, why = b->error().message;
        if (!allocated) {
            // The driver ran out of memory: the same vertices again in chunks half as large.
            if (chunk <= 64)
                return fail("the GPU moments cannot allocate their buffers even for 64 vertices (" + why +
                            "); lower --gpu-memory-budget or use --device cpu");
            chunk = std::max<std::size_t>(64, chunk / 2 / 64 * 64);
            m_lastChunk = chunk;
            continue;
        }
        positions->bindStorage(0);
        normals->bindStorage(1);
        table->bindStorage(2);
        bitBuffer->bindStorage(3);
        rankBuffer->bindStorage(4);
        rgbBuffer->bindStorage(5);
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
    job.report(1.0, "accumulating moments on the GPU");
    return {};
}

}  // namespace relume::samples
