#pragma once
// The one chunk planner of the GPU stages (moments, normal equations, fits): how many vertices a
// stage processes at once so that its buffers stay within a memory budget and every buffer within
// the driver's largest storage block. Chunks are multiples of 64 vertices (the accumulators'
// bit-index words); a mesh larger than one chunk is processed chunk by chunk.
#include <cstddef>

#include "gpu/context.h"

namespace relume::gpu {

// Vertices one chunk holds: `memoryBudget` bytes (0: the device's default) over `bytesPerVertex`
// (all the stage's buffers), no more than the storage-block limit allows the largest buffer
// (`largestPerVertex` bytes a vertex); a multiple of 64, at least 64, at most `vertices` rounded
// up to 64.
std::size_t chunkVertices(const DeviceInfo& device, std::size_t memoryBudget, std::size_t vertices,
                          std::size_t bytesPerVertex, std::size_t largestPerVertex);

}  // namespace relume::gpu
