#include "samples/gpu_chunk.h"

#include <algorithm>

#include "samples/moments.h"

namespace relume::samples {

void gatherChunkSamples(const std::vector<const PhotoSamples*>& photos, const std::vector<std::uint32_t>& groupOf,
                        std::size_t begin, std::size_t count, GpuChunkSamples& out) {
    const std::size_t w0 = begin >> 6, w1 = (begin + count + 63) >> 6;
    out.photos.resize(photos.size());
    out.bits.clear();
    out.ranks.clear();
    out.rgb.clear();
    for (std::size_t k = 0; k < photos.size(); ++k) {
        const PhotoSamples& ps = *photos[k];
        const std::uint32_t first = ps.rank()[w0];
        const std::size_t last = w1 < ps.rank().size() ? ps.rank()[w1] : ps.keptCount();
        GpuPhotoEntry& g = out.photos[k];
        g.light[0] = ps.light().x(), g.light[1] = ps.light().y(), g.light[2] = ps.light().z();
        g.light[3] = static_cast<float>(ps.rangeExponent());
        g.offsets[0] = static_cast<std::uint32_t>(out.bits.size());
        g.offsets[1] = static_cast<std::uint32_t>(out.ranks.size());
        g.offsets[2] = static_cast<std::uint32_t>(out.rgb.size());
        g.offsets[3] = groupOf[k];
        out.bits.insert(out.bits.end(), ps.bits().begin() + static_cast<std::ptrdiff_t>(w0),
                        ps.bits().begin() + static_cast<std::ptrdiff_t>(std::min(w1, ps.bits().size())));
        for (std::size_t w = w0; w < w1; ++w) out.ranks.push_back((w < ps.rank().size() ? ps.rank()[w] : first) - first);
        const auto* samples = reinterpret_cast<const std::uint16_t*>(ps.rgb().data());
        out.rgb.insert(out.rgb.end(), samples + 3 * first, samples + 3 * last);
    }
    if (out.rgb.size() % 2) out.rgb.push_back(0);
}

GpuAccumulationInput accumulationInput(const SampleStore& store) {
    GpuAccumulationInput in;
    std::vector<std::uint32_t> groupOfPhoto;  // per photo of the store
    for (const auto& c : cameraCenterGroups(store, groupOfPhoto)) in.centers.insert(in.centers.end(), {c.x(), c.y(), c.z(), 0.0f});
    for (std::size_t p : accumulationOrder(store)) {
        in.photos.push_back(&store.photos()[p]);
        in.groupOf.push_back(groupOfPhoto[p]);
    }
    return in;
}

GpuAccumulationInput accumulationInput(const PhotoSamples& photo) {
    const Eigen::Vector3f c = photo.cameraCenter();
    return {{&photo}, {0}, {c.x(), c.y(), c.z(), 0.0f}};
}

void GpuChunkBuffers::bind(unsigned first) const {
    photos.bindStorage(first);
    bits.bindStorage(first + 1);
    ranks.bindStorage(first + 2);
    rgb.bindStorage(first + 3);
}

Expected<GpuChunkBuffers> uploadChunkSamples(const GpuChunkSamples& samples) {
    auto photos = gpu::uploadBuffer(samples.photos.data(), samples.photos.size() * sizeof(GpuPhotoEntry));
    auto bits = gpu::uploadBuffer(samples.bits.data(), samples.bits.size() * sizeof(std::uint64_t));
    auto ranks = gpu::uploadBuffer(samples.ranks.data(), samples.ranks.size() * sizeof(std::uint32_t));
    auto rgb = gpu::uploadBuffer(samples.rgb.data(), samples.rgb.size() * sizeof(std::uint16_t));
    for (auto* b : {&photos, &bits, &ranks, &rgb})
        if (!*b) return std::unexpected(b->error());
    return GpuChunkBuffers{std::move(*photos), std::move(*bits), std::move(*ranks), std::move(*rgb)};
}

Expected<gpu::Buffer> chunkSums(bool addTo, const void* current, std::size_t bytes) {
    return addTo ? gpu::uploadBuffer(current, bytes) : gpu::Buffer::create(bytes);
}

Status halveChunk(std::size_t& chunk, const std::string& what, const std::string& why) {
    if (chunk <= 64)
        return fail(ErrorCode::GpuMemory, what + " cannot allocate their buffers even for 64 vertices (" + why +
                    "); a smaller GPU memory budget processes it in chunks, or the CPU does it");
    chunk = std::max<std::size_t>(64, chunk / 2 / 64 * 64);
    return {};
}

}  // namespace relume::samples
