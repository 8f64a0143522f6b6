#include "pipeline/compute_engine.h"

#include "fit/basis_fitter.h"
namespace relume::pipeline {

Expected<GpuStages> GpuStages::create(gpu::Context& context) {
    auto fitter = fit::GpuFitter::create(context);
    if (!fitter) return std::unexpected(fitter.error());
    auto basisFitter = fit::GpuBasisFitter::create(context);
    if (!basisFitter) return std::unexpected(basisFitter.error());
    auto moments = samples::GpuMoments::create(context);
    if (!moments) return std::unexpected(moments.error());
    auto equations = samples::GpuNormalEquations::create(context);
    if (!equations) return std::unexpected(equations.error());
    auto projector = samples::GpuProjector::create(context);
    if (!projector) return std::unexpected(projector.error());
    auto renderer = render::GpuRelightRenderer::create(context);
    if (!renderer) return std::unexpected(renderer.error());
    auto scorer = suggest::GpuScorer::create(context);
    if (!scorer) return std::unexpected(scorer.error());
    auto idRaster = raster::IdRaster::onGpu(context);
    if (!idRaster) return std::unexpected(idRaster.error());
    return GpuStages{&context,
                     std::move(*fitter),
                     std::move(*basisFitter),
                     std::move(*moments),
                     std::move(*equations),
                     std::move(*projector),
                     std::move(*renderer),
                     std::move(*scorer),
                     std::move(*idRaster)};
}

Expected<ComputeEngine> ComputeEngine::onGpu(gpu::Context& context, const fit::GpuFitOptions& options) {
    auto stages = GpuStages::create(context);
    if (!stages) return std::unexpected(stages.error());
    ComputeEngine e;
    e.m_gpu = std::make_shared<GpuStages>(std::move(*stages));
    e.m_options = options;
    return e;
}

samples::GpuMomentsOptions ComputeEngine::accumulatorOptions() const {
    samples::GpuMomentsOptions o;
    o.memoryBudget = m_options.memoryBudget;
    return o;
}

Expected<samples::PhotoSamples> ComputeEngine::project(const model::Mesh& mesh, const model::Camera& camera,
                                                       const Eigen::Vector3d& light, const cv::Mat& photo, int photoId,
                                                       const samples::ProjectionOptions& options, const Job& job,
                                                       samples::ProjectionStats* counts, bool* onGpu,
                                                       const Notice& notice) {
    if (onGpu) *onGpu = false;
    if (m_gpu) {
        auto projected = m_gpu->projector.project(mesh, camera, light, photo, photoId, options, job, counts);
        if (projected) {
            if (onGpu) *onGpu = true;
            return projected;
        }
        notice("projected on the CPU (" + projected.error().message + ")");
    }
    return samples::projectPhoto(mesh, camera, light, photo, photoId, options, job, counts);
}

Status ComputeEngine::build(model::ReflectanceModel m, const model::Mesh& mesh, const samples::SampleStore& store,
                            samples::Moments& out, const Job& job, bool onCpu) {
    if (m_gpu && !onCpu) return m_gpu->moments.build(m, mesh, store, out, accumulatorOptions(), job);
    out.rebuild(m, mesh, store, job.threads());
    return {};
}

Status ComputeEngine::build(model::ReflectanceModel m, model::FitDomain domain, const model::Mesh& mesh,
                            const samples::SampleStore& store, samples::NormalEquations& out, const Job& job, bool onCpu) {
    if (m_gpu && !onCpu) return m_gpu->equations.build(m, domain, mesh, store, out, accumulatorOptions(), job);
    out.rebuild(m, domain, mesh, store, job.threads());
    return {};
}

namespace {

// One photo into (or out of) either kind of sums: on the CPU, or by the GPU accumulator `gpu`.
template <class Sums, class GpuAccumulator>
bool addPhoto(GpuAccumulator* gpu, const samples::GpuMomentsOptions& options, const model::Mesh& mesh,
              const samples::PhotoSamples& photo, double sign, Sums& sums, const Job& job,
              const ComputeEngine::Notice& notice) {
    if (!gpu) {
        if (sign > 0) sums.add(mesh, photo, job.threads());
        else sums.subtract(mesh, photo, job.threads());
        return true;
    }
    if (auto st = gpu->add(mesh, photo, sign, sums, options, job); !st) {
        notice("the GPU could not add photo " + std::to_string(photo.photoId()) + "'s samples (" + st.error().message +
               "); the sums are rebuilt on the CPU");
        return false;
    }
    return true;
}

}  // namespace

bool ComputeEngine::add(const model::Mesh& mesh, const samples::PhotoSamples& photo, double sign, samples::Moments& sums,
                        const Job& job, const Notice& notice) {
    return addPhoto(m_gpu ? &m_gpu->moments : nullptr, accumulatorOptions(), mesh, photo, sign, sums, job, notice);
}

bool ComputeEngine::add(const model::Mesh& mesh, const samples::PhotoSamples& photo, double sign,
                        samples::NormalEquations& sums, const Job& job, const Notice& notice) {
    return addPhoto(m_gpu ? &m_gpu->equations : nullptr, accumulatorOptions(), mesh, photo, sign, sums, job, notice);
}

Status ComputeEngine::fit(const samples::Moments& sums, const fit::FitOptions& options, fit::FitResult& out, const Job& job) {
    if (m_gpu) return m_gpu->fitter.fit(sums, options, out, m_options, job);
    fit::fitVertices(sums, options, job, out);
    return {};
}

Status ComputeEngine::fit(const samples::NormalEquations& sums, const fit::FitOptions& options, fit::FitResult& out,
                          const Job& job) {
    if (m_gpu) return m_gpu->basisFitter.fit(sums, options, out, m_options, job);
    fit::fitVertices(sums, options, job, out);
    return {};
}

fit::ResidentFit ComputeEngine::residentFit() const { return m_gpu ? m_gpu->fitter.residentFit() : fit::ResidentFit{}; }

render::RenderResult ComputeEngine::render(const model::Mesh& mesh, const fit::FitResult& fit, const model::Camera& camera,
                                           const Eigen::Vector3d& light, const render::RenderOptions& options,
                                           const Job& job, const Notice& notice) const {
    if (m_gpu) {
        auto r = m_gpu->renderer.render(mesh, fit, camera, light, options, job);
        if (r) return std::move(*r);
        notice("rendered on the CPU (" + r.error().message + ")");
    }
    return render::renderRelit(mesh, fit, camera, light, options, job);
}

}  // namespace relume::pipeline
