#include "gpu/chunk_plan.h"

#include <algorithm>

namespace relume::gpu {

std::size_t chunkVertices(const DeviceInfo& device, std::size_t memoryBudget, std::size_t vertices,
                          std::size_t bytesPerVertex, std::size_t largestPerVertex) {
    const std::size_t budget = memoryBudget ? memoryBudget : device.defaultMemoryBudget();
    std::size_t chunk = budget / std::max<std::size_t>(bytesPerVertex, 1);
    if (device.maxStorageBlockBytes > 0)
        chunk = std::min(chunk, static_cast<std::size_t>(device.maxStorageBlockBytes) / std::max<std::size_t>(largestPerVertex, 1));
    chunk = std::max<std::size_t>(64, chunk / 64 * 64);
    return std::min(chunk, (vertices + 63) / 64 * 64);
}

}  // namespace relume::gpu
