#pragma once
// One chunk of vertices' samples laid out for the GPU accumulators (samples/gpu_moments.h,
// samples/gpu_normal_equations.h): for every photo in accumulation order its light, the chunk's
// words of its bit index, their ranks from the chunk's first sample, and the chunk's 16-bit
// samples, with offsets into the shared arrays. Chunks start at multiples of 64 vertices.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "base/error.h"
#include "gpu/gl_objects.h"
#include "samples/sample_store.h"

namespace relume::samples {

struct GpuPhotoEntry {  // std430 layout of `Photo` in the shaders
    float light[4];            // the world light; w: the photo's range exponent (PhotoSamples::rangeExponent)
    std::uint32_t offsets[4];  // first bit word, first rank, first 16-bit value, camera-centre group
};

struct GpuChunkSamples {
    std::vector<GpuPhotoEntry> photos;
    std::vector<std::uint64_t> bits;
    std::vector<std::uint32_t> ranks;
    std::vector<std::uint16_t> rgb;  // padded to an even count (two values a uint)
};

// The samples of vertices [begin, begin + count) of `photos`, in that order (groupOf: each one's
// camera-centre group, samples::cameraCenterGroups).
void gatherChunkSamples(const std::vector<const PhotoSamples*>& photos, const std::vector<std::uint32_t>& groupOf,
                        std::size_t begin, std::size_t count, GpuChunkSamples& out);

// What a GPU accumulator sums: every photo of a store in accumulationOrder with its centre
// group (a rebuild), or one photo alone (adding or taking out one photo).
struct GpuAccumulationInput {
    std::vector<const PhotoSamples*> photos;
    std::vector<std::uint32_t> groupOf;  // per entry of photos
    std::vector<float> centers;          // vec4 per camera-centre group
};
GpuAccumulationInput accumulationInput(const SampleStore& store);
GpuAccumulationInput accumulationInput(const PhotoSamples& photo);

// A chunk's samples on the GPU: the photo table, bit index, ranks and 16-bit samples, bound at
// four consecutive bindings from `first` (the shaders' Photos, Bits, Ranks, Rgb).
struct GpuChunkBuffers {
    gpu::Buffer photos{gpu::NoCreate}, bits{gpu::NoCreate}, ranks{gpu::NoCreate}, rgb{gpu::NoCreate};
    void bind(unsigned first) const;
};
Expected<GpuChunkBuffers> uploadChunkSamples(const GpuChunkSamples& samples);

// A chunk's sums: the current ones uploaded when a photo is added to them in place (addTo), else
// `bytes` of fresh storage for a rebuild to write.
Expected<gpu::Buffer> chunkSums(bool addTo, const void* current, std::size_t bytes);

// The error of an allocation that failed, else null: the first step of a chunk's retry.
template <class T>
const Error* errorOf(const Expected<T>& allocation) {
    return allocation ? nullptr : &allocation.error();
}

// After the driver refused a chunk's buffers (`why`): the chunk halved, a multiple of 64, for the
// same vertices again; an error naming `what` when it holds 64 vertices already.
Status halveChunk(std::size_t& chunk, const std::string& what, const std::string& why);

}  // namespace relume::samples
