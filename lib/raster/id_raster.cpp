#include "raster/id_raster.h"

#include "base/log.h"
#include "raster/gpu_rasterizer.h"

namespace relume::raster {

struct IdRaster::Gpu {
    gpu::Context* context;
    GpuRasterizer rasterizer;
    GpuMesh mesh;         // uploaded on first use, kept while the same mesh comes again
    bool failed = false;  // after a failure, the CPU for good (one warning, not one per render)
};

Expected<IdRaster> IdRaster::onGpu(gpu::Context& context) {
    auto rasterizer = GpuRasterizer::create(context);
    if (!rasterizer) return std::unexpected(rasterizer.error());
    IdRaster r;
    r.m_gpu = std::make_shared<Gpu>(Gpu{&context, std::move(*rasterizer), GpuMesh{}, false});
    return r;
}

DepthBuffer IdRaster::ids(const model::Mesh& mesh, const std::vector<ScreenVertex>& screen, int width, int height,
                          int threads, float edgeSlack) const {
    if (m_gpu && !m_gpu->failed) {
        auto ids = [&]() -> Expected<DepthBuffer> {
            if (auto st = m_gpu->context->makeCurrent(); !st) return std::unexpected(st.error());
            if (auto st = m_gpu->mesh.upload(mesh); !st) return std::unexpected(st.error());
            auto map = m_gpu->rasterizer.rasterize(screen, m_gpu->mesh, width, height, edgeSlack, true);
            if (!map) return std::unexpected(map.error());
            DepthBuffer out;
            out.width = width;
            out.height = height;
            out.triangle.resize(static_cast<std::size_t>(width) * height);
            if (auto st = map->ids.download(0, out.triangle.size() * sizeof(std::uint32_t), out.triangle.data()); !st)
                return std::unexpected(st.error());
            return out;
        }();
        if (ids) return std::move(*ids);
        m_gpu->failed = true;
        log::warning("GPU rasterisation failed (" + ids.error().message + "); using the CPU");
    }
    return rasterize(screen, mesh.triangles, width, height, {true, threads, edgeSlack});
}

}  // namespace relume::raster
