#include "samples/gpu_projection.h"

#include <algorithm>

#include "gpu/shaders.h"
#include "raster/rasterizer.h"

namespace relume::samples {

namespace {

std::unexpected<Error> allocationFailed(const Error& e) {
    return fail(ErrorCode::GpuMemory, "the GPU projection cannot allocate its buffers (" + e.message + "); the CPU can project it");
}

}  // namespace

Expected<GpuProjector> GpuProjector::create(gpu::Context& context) {
    if (auto st = context.makeCurrent(); !st) return std::unexpected(st.error());
    auto rasterizer = raster::GpuRasterizer::create(context);
    if (!rasterizer) return std::unexpected(rasterizer.error());
    auto project = gpu::loadComputeProgram("project_photo.comp");
    if (!project) return std::unexpected(project.error());
    return GpuProjector(context, std::move(*rasterizer), std::move(*project));
}

Expected<PhotoSamples> GpuProjector::project(const model::Mesh& mesh, const model::Camera& camera,
                                             const Eigen::Vector3d& light, const cv::Mat& photo, int photoId,
                                             const ProjectionOptions& options, const Job& job, ProjectionStats* stats) {
    if (photo.type() != CV_32FC3 || !photo.isContinuous()) return fail("internal: the photo must be continuous linear RGB float");
    if (photo.cols != camera.width || photo.rows != camera.height)
        return fail("the photo is " + std::to_string(photo.cols) + "×" + std::to_string(photo.rows) +
                    " but its view's camera is " + std::to_string(camera.width) + "×" + std::to_string(camera.height));
    if (!options.mask.empty() && (options.mask.size() != photo.size() || options.mask.type() != CV_8U))
        return fail("the mask must be an 8-bit image of the photo's size");
    // Bands of rows within one storage block: `bandRows` own rows each, plus the next row.
    const std::size_t rowBytes = static_cast<std::size_t>(photo.cols) * 3 * sizeof(float);
    std::size_t limit = m_bandLimit;
    if (const auto block = m_context->info().maxStorageBlockBytes; block > 0)
        limit = limit ? std::min(limit, static_cast<std::size_t>(block)) : static_cast<std::size_t>(block);
    int bandRows = photo.rows;
    if (limit && static_cast<std::size_t>(photo.rows) * rowBytes > limit) {
        bandRows = static_cast<int>(limit / rowBytes) - 1;
        if (bandRows < 1) return fail("a photo row does not fit one GPU storage block; project it on the CPU");
    }
    if (auto st = m_context->makeCurrent(); !st) return std::unexpected(st.error());
    if (auto st = m_mesh.upload(mesh); !st) return allocationFailed(st.error());
    m_lastBands = 0;
    const Eigen::Vector3f l = light.cast<float>().normalized();
    const std::size_t n = mesh.vertexCount();
    const float constantBias = options.depthTest.constantBias * model::bounds(mesh).diagonal();

    job.report(0.0, "depth map on the GPU");
    const model::Camera mapCamera = raster::CameraDepthMap::mapCameraFor(camera, options.depthMapSize);
    auto cameraDepth = m_rasterizer.rasterize(raster::projectPinhole(mesh, mapCamera), m_mesh,
                                              mapCamera.width, mapCamera.height, raster::kSamplingSlack, false);
    if (!cameraDepth) return allocationFailed(cameraDepth.error());
    job.checkCancelled();
    job.report(0.3, "shadow map on the GPU");
    const int shadowSize = options.depthMapSize;
    const raster::ShadowFrame frame = raster::ShadowMap::frameFor(mesh, l, shadowSize);
    gpu::Buffer shadowDepth(gpu::NoCreate);
    if (options.keepShadowed) {
        auto none = gpu::uploadBuffer(nullptr, 4);
        if (!none) return allocationFailed(none.error());
        shadowDepth = std::move(*none);
    } else {
        auto shadow = m_rasterizer.rasterize(raster::ShadowMap::screenVertices(mesh, frame), m_mesh,
                                             shadowSize, shadowSize, raster::RasterOptions{}.edgeSlack, false);
        if (!shadow) return allocationFailed(shadow.error());
        shadowDepth = std::move(shadow->depth);
    }
    job.checkCancelled();
    job.report(0.6, "sampling on the GPU");

    // The parameter slots of project_photo.comp.
    const Eigen::Matrix3f R = camera.R.cast<float>();
    const Eigen::Vector3f t = camera.t.cast<float>(), center = camera.center().cast<float>();
    std::vector<float> pf;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) pf.push_back(R(r, c));
    for (const Eigen::Vector3f* v : {&t, &center, &l, &frame.u, &frame.v})
        pf.insert(pf.end(), {v->x(), v->y(), v->z()});
    const auto& d = options.depthTest;
    pf.insert(pf.end(), {frame.originU, frame.originV, frame.scale, d.normalOffset, d.slopeScale, d.maxTan, constantBias,
                         constantBias, static_cast<float>(std::max(0.0, options.minCosView)),
                         static_cast<float>(std::max(0.0, options.minCosLight)), static_cast<float>(options.saturation)});
    std::vector<double> pd = {mapCamera.fx, mapCamera.fy, mapCamera.cx, mapCamera.cy,
                              camera.fx,    camera.fy,    camera.cx,    camera.cy};
    pd.insert(pd.end(), camera.dist.begin(), camera.dist.end());
    std::vector<std::int32_t> pi = {mapCamera.width, mapCamera.height, photo.cols, photo.rows, shadowSize,
                                    options.mask.empty() ? 0 : 1, static_cast<std::int32_t>(n),
                                    options.keepShadowed ? 1 : 0, camera.hasDistortion() ? 1 : 0, 0, 0, 0};
    std::vector<std::uint8_t> maskBytes;
    if (!options.mask.empty()) {
        const cv::Mat m = options.mask.isContinuous() ? options.mask : options.mask.clone();
        maskBytes.assign(m.data, m.data + m.total());
        maskBytes.resize((maskBytes.size() + 3) / 4 * 4, 0);
    }
    auto maskBuffer = gpu::uploadBuffer(maskBytes.data(), maskBytes.size());
    auto pfBuffer = gpu::uploadBuffer(pf.data(), pf.size() * sizeof(float));
    auto pdBuffer = gpu::uploadBuffer(pd.data(), pd.size() * sizeof(double));
    auto result = gpu::Buffer::create(std::max<std::size_t>(n, 1) * 4 * sizeof(float));
    for (auto* b : {&maskBuffer, &pfBuffer, &pdBuffer, &result})
        if (!*b) return allocationFailed(b->error());
    for (int first = 0; first < photo.rows; first += bandRows) {
        const int end = std::min(photo.rows, first + bandRows), stored = std::min(photo.rows, end + 1) - first;
        auto band = gpu::uploadBuffer(photo.ptr<float>(first), static_cast<std::size_t>(stored) * rowBytes);
        pi[9] = first, pi[10] = first, pi[11] = end;
        auto piBuffer = gpu::uploadBuffer(pi.data(), pi.size() * sizeof(std::int32_t));
        if (!band) return allocationFailed(band.error());
        if (!piBuffer) return allocationFailed(piBuffer.error());
        m_mesh.vertices().bindStorage(0);
        cameraDepth->depth.bindStorage(2);
        shadowDepth.bindStorage(3);
        band->bindStorage(4);
        maskBuffer->bindStorage(5);
        pfBuffer->bindStorage(6);
        pdBuffer->bindStorage(7);
        piBuffer->bindStorage(8);
        result->bindStorage(9);
        m_project.dispatch(n);
        ++m_lastBands;
    }
    std::vector<float> values(n * 4);
    if (n)
        if (auto st = result->download(0, values.size() * sizeof(float), values.data()); !st)
            return std::unexpected(st.error());
    job.checkCancelled();

    using projection::Outcome;
    std::vector<Outcome> outcome(n);
    std::vector<Rgb16> colour(n);
    for (std::size_t v = 0; v < n; ++v) {
        outcome[v] = static_cast<Outcome>(static_cast<int>(values[4 * v + 3]));
        if (outcome[v] != Outcome::Kept) continue;
        const auto rgb = projection::finishSample({values[4 * v], values[4 * v + 1], values[4 * v + 2]}, options);
        if (rgb) colour[v] = *rgb;
        else outcome[v] = Outcome::BeyondRange;
    }
    auto out = projection::assemble(photoId, center, l, outcome, colour, options, stats);
    job.report(1.0, "sampling on the GPU");
    return out;
}

}  // namespace relume::samples
