#include "render/gpu_relight_renderer.h"

#include <algorithm>

#include "gpu/shaders.h"
#include "raster/surface_hit.h"
#include "raster/views.h"

namespace relume::render {

Expected<GpuRelightRenderer> GpuRelightRenderer::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto rasterizer = raster::GpuRasterizer::create(context);
    if (!rasterizer) return std::unexpected(rasterizer.error());
    auto shade = gpu::loadComputeProgram("render_relit.comp");
    if (!shade) return std::unexpected(shade.error());
    return GpuRelightRenderer(context, std::move(*rasterizer), std::move(*shade));
}

Expected<RenderResult> GpuRelightRenderer::render(const model::Mesh& mesh, const fit::FitResult& fit,
                                                  const model::Camera& camera, const Eigen::Vector3d& light,
                                                  const RenderOptions& options, const Job& job,
                                                  const fit::ResidentFit* resident) {
    auto frame = renderOnGpu(mesh, fit, camera, light, options, job, resident);
    if (!frame) return std::unexpected(frame.error());
    const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
    RenderResult out;
    out.rgba = cv::Mat(camera.height, camera.width, CV_32FC4);
    out.modelled = cv::Mat(camera.height, camera.width, CV_8U);
    if (auto st = frame->colour.download(0, pixels * 4 * sizeof(float), out.rgba.ptr<float>()); !st)
        return std::unexpected(st.error());
    std::vector<std::uint32_t> mask(pixels);
    if (auto st = frame->modelled.download(0, pixels * sizeof(std::uint32_t), mask.data()); !st)
        return std::unexpected(st.error());
    std::transform(mask.begin(), mask.end(), out.modelled.ptr<std::uint8_t>(), [](std::uint32_t m) {
        return static_cast<std::uint8_t>(m);
    });
    job.report(1.0, "rendering on the GPU");
    return out;
}

Expected<GpuFrame> GpuRelightRenderer::renderOnGpu(const model::Mesh& mesh, const fit::FitResult& fit,
                                                   const model::Camera& camera, const Eigen::Vector3d& light,
                                                   const RenderOptions& options, const Job& job,
                                                   const fit::ResidentFit* resident) {
    if (resident && (!resident->coefficients || !resident->degrees || !model::isPolynomial(fit.model)))
        return fail("internal: resident coefficients are the GPU fitter's, of a polynomial model");
    if (!resident && fit.vertexCount() != mesh.vertexCount()) return fail("internal: the fit is for another mesh");
    if (auto st = m_context->makeCurrent(); !st) return std::unexpected(st.error());
    if (auto st = m_mesh.upload(mesh); !st) return std::unexpected(st.error());
    const Eigen::Vector3f l = light.cast<float>().normalized();
    const model::ModelInfo& info = model::modelInfo(fit.model);
    const bool fitsShadows = info.fitsShadows;
    const bool shadowTest = options.shadows && !fitsShadows;
    job.report(0.0, "rendering on the GPU");

    // The triangle ids in the undistorted pinhole image, as raster::SurfaceCaster.
    model::Camera pinhole = camera;
    pinhole.dist = {0, 0, 0, 0, 0};
    auto ids = m_rasterizer.rasterize(raster::projectPinhole(mesh, pinhole), m_mesh, camera.width,
                                      camera.height, raster::kSamplingSlack, true);
    if (!ids) return std::unexpected(ids.error());
    const int shadowSize = options.shadowMapSize;
    const raster::ShadowFrame frame = raster::ShadowMap::frameFor(mesh, l, shadowSize);
    gpu::Buffer shadowDepth(gpu::NoCreate);
    if (shadowTest) {
        auto shadow = m_rasterizer.rasterize(raster::ShadowMap::screenVertices(mesh, frame), m_mesh,
                                             shadowSize, shadowSize, raster::RasterOptions{}.edgeSlack, false);
        if (!shadow) return std::unexpected(shadow.error());
        shadowDepth = std::move(shadow->depth);
    } else {
        auto none = gpu::uploadBuffer(nullptr, 4);
        if (!none) return std::unexpected(none.error());
        shadowDepth = std::move(*none);
    }
    job.checkCancelled();
    // The undistorted pixel positions only for a camera with distortion (the shader reads them only
    // then): a viewer's pinhole camera skips a per-pixel OpenCV pass on every frame.
    std::vector<float> undistorted{0.0f, 0.0f};
    if (camera.hasDistortion()) {
        undistorted.clear();
        for (const auto& p : raster::undistortedPixels(camera)) undistorted.insert(undistorted.end(), {p.x(), p.y()});
    }
    // The fit's coefficients, `floats` a vertex, and the states (or the resident ones).
    const int floats = resident ? resident->floatsPerVertex : info.floats();
    std::vector<float> coefficients;
    std::vector<std::uint32_t> states;
    if (!resident) {
        coefficients.resize(fit.vertexCount() * static_cast<std::size_t>(floats));
        states.resize(fit.vertexCount());
        for (std::size_t v = 0; v < fit.vertexCount(); ++v) {
            std::copy_n(fit.coefficients[v].begin(), floats, coefficients.begin() + static_cast<std::ptrdiff_t>(v * floats));
            states[v] = static_cast<std::uint32_t>(fit.state[v]);
        }
    }
    const Eigen::Matrix3f Rt = camera.R.transpose().cast<float>();
    const Eigen::Vector3f center = camera.center().cast<float>();
    std::vector<float> pf;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) pf.push_back(Rt(r, c));
    for (const Eigen::Vector3f* v : {&center, &l, &frame.u, &frame.v}) pf.insert(pf.end(), {v->x(), v->y(), v->z()});
    const raster::DepthTestOptions depthTest;
    pf.insert(pf.end(), {frame.originU, frame.originV, frame.scale, depthTest.normalOffset, depthTest.slopeScale,
                         depthTest.maxTan, depthTest.constantBias * model::bounds(mesh).diagonal(),
                         static_cast<float>(options.ambient), static_cast<float>(camera.fx), static_cast<float>(camera.fy),
                         static_cast<float>(camera.cx), static_cast<float>(camera.cy), options.unobservedColour[0],
                         options.unobservedColour[1], options.unobservedColour[2]});
    for (const int value : {camera.width, camera.height, static_cast<int>(fit.model), info.terms, floats,
                            info.luminance ? 1 : 0, fit.domain == model::FitDomain::Srgb ? 1 : 0, fitsShadows ? 1 : 0,
                            shadowTest ? 1 : 0, shadowSize, camera.hasDistortion() ? 1 : 0, resident ? 1 : 0,
                            fit.learned ? fit.learned->grid : 0})
        pf.push_back(static_cast<float>(value));
    // The learned model's basis (one float for the others: a buffer is bound either way).
    if (info.learnedBasis && !(fit.learned && fit.learned->valid() && fit.learned->terms == info.terms))
        return fail("internal: a learned model is rendered without its basis");
    const std::vector<float> learned = info.learnedBasis ? fit.learned->values : std::vector<float>{0.0f};
    const std::size_t pixels = static_cast<std::size_t>(camera.width) * camera.height;
    auto undistortedBuffer = gpu::uploadBuffer(undistorted.data(), undistorted.size() * sizeof(float));
    auto coefficientBuffer = gpu::uploadBuffer(coefficients.data(), coefficients.size() * sizeof(float));
    auto stateBuffer = gpu::uploadBuffer(states.data(), states.size() * sizeof(std::uint32_t));
    auto params = gpu::uploadBuffer(pf.data(), pf.size() * sizeof(float));
    auto colour = gpu::Buffer::create(std::max<std::size_t>(pixels, 1) * 4 * sizeof(float));
    auto modelled = gpu::Buffer::create(std::max<std::size_t>(pixels, 1) * sizeof(std::uint32_t));
    auto learnedBuffer = gpu::uploadBuffer(learned.data(), learned.size() * sizeof(float));
    for (auto* b : {&undistortedBuffer, &coefficientBuffer, &stateBuffer, &params, &colour, &modelled, &learnedBuffer})
        if (!*b) return std::unexpected(b->error());
    m_mesh.vertices().bindStorage(0);
    m_mesh.triangles().bindStorage(1);
    ids->ids.bindStorage(2);
    undistortedBuffer->bindStorage(3);
    if (resident) {
        resident->coefficients->bindStorage(4);
        resident->degrees->bindStorage(5);
    } else {
        coefficientBuffer->bindStorage(4);
        stateBuffer->bindStorage(5);
    }
    shadowDepth.bindStorage(6);
    params->bindStorage(7);
    colour->bindStorage(8);
    modelled->bindStorage(9);
    learnedBuffer->bindStorage(10);
    m_shade.dispatch(pixels);
    return GpuFrame{std::move(*colour), std::move(*modelled), camera.width, camera.height};
}

}  // namespace relume::render
