#include <algorithm>

#include "gpu/shaders.h"
#include "raster/views.h"
#include "suggest/next_light.h"
#include "suggest/view_samples.h"

namespace relume::suggest {

Expected<GpuScorer> GpuScorer::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto rasterizer = raster::GpuRasterizer::create(context);
    if (!rasterizer) return std::unexpected(rasterizer.error());
    auto program = gpu::loadComputeProgram("score_lights.comp");
    if (!program) return std::unexpected(program.error());
    return GpuScorer(context, std::move(*rasterizer), std::move(*program));
}

Status GpuScorer::prepare(const model::Mesh& mesh, const ViewSamples& s) {
    if (auto st = m_context->makeCurrent(); !st) return st;
    if (auto st = m_mesh.upload(mesh); !st) return st;
    std::vector<float> eyes(s.eyes.size() * 4, 0.0f);
    for (std::size_t k = 0; k < s.eyes.size(); ++k)
        for (int c = 0; c < 3; ++c) eyes[4 * k + c] = s.eyes[k][c];
    auto vertices = gpu::uploadBuffer(s.vertices.data(), s.vertices.size() * sizeof(std::uint32_t));
    auto eyeBuffer = gpu::uploadBuffer(eyes.data(), eyes.size() * sizeof(float));
    auto thetaMax = gpu::uploadBuffer(s.thetaMax.data(), s.thetaMax.size() * sizeof(float));
    auto offsets = gpu::uploadBuffer(s.offsets.data(), s.offsets.size() * sizeof(std::uint32_t));
    auto angles = gpu::uploadBuffer(s.angles.data(), s.angles.size() * sizeof(float));
    auto photoBits = gpu::uploadBuffer(s.photoBits.data(), s.photoBits.size() * sizeof(std::uint32_t));
    for (auto* b : {&vertices, &eyeBuffer, &thetaMax, &offsets, &angles, &photoBits})
        if (!*b)
            return fail(ErrorCode::GpuMemory, "the GPU suggestion cannot hold the view's samples (" + b->error().message +
                                                  "); the CPU can score them");
    m_vertices = std::move(*vertices);
    m_eyes = std::move(*eyeBuffer);
    m_thetaMax = std::move(*thetaMax);
    m_offsets = std::move(*offsets);
    m_angles = std::move(*angles);
    m_photoBits = std::move(*photoBits);
    m_photoWords = s.photoWords;
    m_count = s.vertices.size();
    return {};
}

Status GpuScorer::score(const model::Mesh& mesh, const Eigen::Vector3f& light, const SuggestOptions& o,
                        const LightOrder& nearer, std::vector<float>& partial, std::vector<std::uint8_t>& lit) {
    if (auto st = m_context->makeCurrent(); !st) return st;
    if (o.measure == SuggestMeasure::LightAngle && static_cast<std::size_t>(m_photoWords) * 32 < nearer.cosines.size())
        return fail("the GPU suggestion was prepared without the photos each vertex kept (internal error)");
    const Eigen::Vector3f l = light;
    const raster::ShadowFrame frame = raster::ShadowMap::frameFor(mesh, l, o.shadowMapSize);
    auto shadow = m_rasterizer.rasterize(raster::ShadowMap::screenVertices(mesh, frame), m_mesh, o.shadowMapSize,
                                         o.shadowMapSize, raster::RasterOptions{}.edgeSlack, false);
    if (!shadow) return std::unexpected(shadow.error());
    const raster::DepthTestOptions d;
    std::vector<float> pf;
    for (const Eigen::Vector3f* v : {&frame.l, &frame.u, &frame.v}) pf.insert(pf.end(), {v->x(), v->y(), v->z()});
    pf.insert(pf.end(), {frame.originU, frame.originV, frame.scale, d.normalOffset, d.slopeScale, d.maxTan,
                         d.constantBias * model::bounds(mesh).diagonal(), static_cast<float>(o.minCosLight),
                         static_cast<float>(o.shadowMapSize), static_cast<float>(m_count),
                         o.measure == SuggestMeasure::LightAngle ? 1.0f : 0.0f,
                         static_cast<float>(nearer.photos.size()), static_cast<float>(m_photoWords)});
    auto params = gpu::uploadBuffer(pf.data(), pf.size() * sizeof(float));
    auto order = gpu::uploadBuffer(nearer.photos.data(), nearer.photos.size() * sizeof(std::uint32_t));
    auto cosines = gpu::uploadBuffer(nearer.cosines.data(), nearer.cosines.size() * sizeof(float));
    auto gains = gpu::Buffer::create(std::max<std::size_t>(m_count, 1) * sizeof(float));
    auto reached = gpu::Buffer::create(std::max<std::size_t>(m_count, 1) * sizeof(std::uint32_t));
    for (auto* b : {&params, &order, &cosines, &gains, &reached})
        if (!*b) return std::unexpected(b->error());
    m_mesh.vertices().bindStorage(0);
    m_vertices.bindStorage(1);
    m_eyes.bindStorage(2);
    m_thetaMax.bindStorage(3);
    m_offsets.bindStorage(4);
    m_angles.bindStorage(5);
    shadow->depth.bindStorage(6);
    params->bindStorage(7);
    gains->bindStorage(8);
    reached->bindStorage(9);
    m_photoBits.bindStorage(10);
    order->bindStorage(11);
    cosines->bindStorage(12);
    m_program.dispatch(m_count);
    partial.resize(m_count);
    std::vector<std::uint32_t> flags(m_count);
    if (m_count) {
        if (auto st = gains->download(0, m_count * sizeof(float), partial.data()); !st) return st;
        if (auto st = reached->download(0, m_count * sizeof(std::uint32_t), flags.data()); !st) return st;
    }
    lit.assign(flags.begin(), flags.end());
    return {};
}

}  // namespace relume::suggest
