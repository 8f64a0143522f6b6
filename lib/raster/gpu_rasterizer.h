#pragma once
// The GPU twin of raster::rasterize (shaders/rasterize_depth.comp): depth maps from screen
// vertices, equal to the CPU's maps (the same edge tests and arithmetic, kept by an atomic max on
// order-preserving bits), and optionally each pixel's triangle (the lowest index among those at
// the map's depth, as the CPU keeps). The maps stay on the GPU as buffers for the shaders that
// test against them (projection, relighting).
#include <vector>

#include "base/error.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "model/mesh.h"
#include "raster/rasterizer.h"

namespace relume::raster {

struct GpuDepthMap {
    int width = 0, height = 0;
    gpu::Buffer depth{gpu::NoCreate};  // ordered float bits per pixel, 0 where empty
    gpu::Buffer ids{gpu::NoCreate};    // triangle per pixel, 0xFFFFFFFF where empty; only on request
};

// A mesh resident on the GPU for the shaders that rasterise and shade it: per vertex the position,
// the normal and the basis-frame normal as three vec4s, and the triangles (3 indices each).
// upload() is free when the same mesh object comes again with its arrays unchanged in place and
// size (a mesh edited in place keeping its arrays needs a new GpuMesh).
class GpuMesh {
public:
    Status upload(const model::Mesh& mesh);
    const gpu::Buffer& vertices() const { return m_vertices; }
    const gpu::Buffer& triangles() const { return m_triangles; }
    std::size_t triangleCount() const { return m_triangleCount; }

private:
    const model::Mesh* m_mesh = nullptr;
    const void* m_positionsData = nullptr;
    std::size_t m_vertexCount = 0, m_triangleCount = 0;
    gpu::Buffer m_vertices{gpu::NoCreate}, m_triangles{gpu::NoCreate};
};

class GpuRasterizer {
public:
    static Expected<GpuRasterizer> create(gpu::Context& context);

    // The screen vertices of `mesh`'s vertices, its triangles taken from the GPU.
    Expected<GpuDepthMap> rasterize(const std::vector<ScreenVertex>& vertices, const GpuMesh& mesh, int width,
                                    int height, float edgeSlack, bool triangleIds) const;

private:
    GpuRasterizer(gpu::ComputeProgram depth, gpu::ComputeProgram ids)
        : m_depth(std::move(depth)), m_ids(std::move(ids)) {}
    gpu::ComputeProgram m_depth, m_ids;
};

}  // namespace relume::raster
