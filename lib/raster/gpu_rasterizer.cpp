#include "raster/gpu_rasterizer.h"

#include <algorithm>

#include "gpu/shaders.h"

namespace relume::raster {

Expected<GpuRasterizer> GpuRasterizer::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto depth = gpu::loadComputeProgram("rasterize_depth.comp");
    if (!depth) return std::unexpected(depth.error());
    auto ids = gpu::loadComputeProgram("rasterize_depth.comp", {"TRIANGLE_IDS"});
    if (!ids) return std::unexpected(ids.error());
    return GpuRasterizer(std::move(*depth), std::move(*ids));
}

Status GpuMesh::upload(const model::Mesh& mesh) {
    if (m_mesh == &mesh && m_positionsData == mesh.positions.data() && m_vertexCount == mesh.vertexCount() &&
        m_triangleCount == mesh.triangles.size())
        return {};
    m_mesh = nullptr;
    std::vector<float> v(std::max<std::size_t>(mesh.vertexCount(), 1) * 12, 0.0f);
    for (std::size_t i = 0; i < mesh.vertexCount(); ++i)
        for (int k = 0; k < 3; ++k) {
            v[12 * i + k] = mesh.positions[i][k];
            v[12 * i + 4 + k] = mesh.normals[i][k];
            v[12 * i + 8 + k] = mesh.frameNormal(i)[k];
        }
    auto vertices = gpu::Buffer::create(v.size() * sizeof(float), v.data());
    if (!vertices) return std::unexpected(vertices.error());
    const std::size_t triangleBytes = std::max<std::size_t>(mesh.triangles.size() * sizeof(model::Triangle), 4);
    auto triangles = gpu::Buffer::create(triangleBytes, mesh.triangles.empty() ? nullptr : mesh.triangles.data());
    if (!triangles) return std::unexpected(triangles.error());
    m_vertices = std::move(*vertices);
    m_triangles = std::move(*triangles);
    m_mesh = &mesh;
    m_positionsData = mesh.positions.data();
    m_vertexCount = mesh.vertexCount();
    m_triangleCount = mesh.triangles.size();
    return {};
}

Expected<GpuDepthMap> GpuRasterizer::rasterize(const std::vector<ScreenVertex>& vertices, const GpuMesh& mesh,
                                               int width, int height, float edgeSlack, bool triangleIds) const {
    const std::size_t count = mesh.triangleCount();
    std::vector<float> screen(std::max<std::size_t>(vertices.size(), 1) * 4, 0.0f);
    for (std::size_t i = 0; i < vertices.size(); ++i) {
        const auto& v = vertices[i];
        screen[4 * i] = v.x, screen[4 * i + 1] = v.y, screen[4 * i + 2] = v.w, screen[4 * i + 3] = v.valid ? 1.0f : 0.0f;
    }
    const std::size_t pixels = static_cast<std::size_t>(width) * height;
    auto screenBuffer = gpu::Buffer::create(screen.size() * sizeof(float), screen.data());
    if (!screenBuffer) return std::unexpected(screenBuffer.error());
    GpuDepthMap map;
    map.width = width;
    map.height = height;
    {
        const std::vector<std::uint32_t> empty(pixels, 0u);
        auto depth = gpu::Buffer::create(pixels * sizeof(std::uint32_t), empty.data());
        if (!depth) return std::unexpected(depth.error());
        map.depth = std::move(*depth);
    }
    for (const gpu::ComputeProgram* program : {&m_depth, &m_ids}) {
        if (program == &m_ids) {
            if (!triangleIds) break;
            const std::vector<std::uint32_t> none(pixels, 0xFFFFFFFFu);
            auto ids = gpu::Buffer::create(pixels * sizeof(std::uint32_t), none.data());
            if (!ids) return std::unexpected(ids.error());
            map.ids = std::move(*ids);
            map.ids.bindStorage(3);
        }
        screenBuffer->bindStorage(0);
        mesh.triangles().bindStorage(1);
        map.depth.bindStorage(2);
        program->set("uTriangles", static_cast<std::uint32_t>(count));
        program->set("uWidth", width);
        program->set("uHeight", height);
        program->set("uSlack", edgeSlack);
        program->dispatch(count);
    }
    return map;
}

}  // namespace relume::raster
