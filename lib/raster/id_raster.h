#pragma once
// Triangle-id buffers for work that shades on the CPU (the alignment's renders, which are redrawn
// hundreds of times per search): rasterised on the GPU when made with a context (GpuRasterizer,
// whose maps equal the CPU's up to depth-test ties, read back), else by the CPU rasteriser. A GPU
// failure falls back to the CPU with a warning, since both give the same buffer. Copies share the
// GPU state (the resident mesh): use them from one thread, as a GL context is.
#include <memory>
#include <vector>

#include "base/error.h"
#include "model/mesh.h"
#include "raster/rasterizer.h"

namespace relume::gpu {
class Context;
}

namespace relume::raster {

class IdRaster {
public:
    IdRaster() = default;  // the CPU rasteriser
    static Expected<IdRaster> onGpu(gpu::Context& context);
    bool gpu() const { return m_gpu != nullptr; }

    // The triangle ids of `mesh` (screen vertices `screen`) in a width × height image, as
    // rasterize(..., {keepTriangleIds = true}) gives them; on the GPU only `triangle` is filled.
    DepthBuffer ids(const model::Mesh& mesh, const std::vector<ScreenVertex>& screen, int width, int height,
                    int threads, float edgeSlack = 1e-5f) const;

private:
    struct Gpu;
    std::shared_ptr<Gpu> m_gpu;
};

}  // namespace relume::raster
