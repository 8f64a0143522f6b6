#pragma once
// Where the pipeline's computing runs: the CPU, or the GPU stages built once on one context,
// with the choice and the fallback to the CPU in one place (as raster::IdRaster does for its
// renders). The Session computes through it and never asks which device it is; the bench reaches
// the same GPU stages (gpuStages()) to time them.
//
// Fallback policy: a photo the GPU cannot project (beyond its storage-block limit, out of
// memory) is projected on the CPU, and a render the GPU cannot make is made on the CPU, each with
// a notice; a GPU failure while adding one photo's sums invalidates them (the caller rebuilds on
// the CPU, with a notice); a failed GPU rebuild or fit is an error (the budget is the user's to
// change). All GPU calls run on the thread where the engine's context is current (the worker).
#include <functional>
#include <memory>
#include <string>

#include "align/mi_refine.h"
#include "fit/fitter.h"
#include "fit/gpu_basis_fitter.h"
#include "fit/gpu_fitter.h"
#include "raster/id_raster.h"
#include "render/gpu_relight_renderer.h"
#include "render/relight_renderer.h"
#include "samples/gpu_moments.h"
#include "samples/gpu_normal_equations.h"
#include "samples/gpu_projection.h"
#include "samples/moments.h"
#include "samples/normal_equations.h"
#include "samples/projection.h"
#include "suggest/next_light.h"

namespace relume::pipeline {

// Every GPU stage of the pipeline on one context (shaders compiled once).
struct GpuStages {
    static Expected<GpuStages> create(gpu::Context& context);
    gpu::Context* context = nullptr;
    fit::GpuFitter fitter;
    fit::GpuBasisFitter basisFitter;
    samples::GpuMoments moments;
    samples::GpuNormalEquations equations;
    samples::GpuProjector projector;
    render::GpuRelightRenderer renderer;
    suggest::GpuScorer scorer;
    raster::IdRaster idRaster;
};

class ComputeEngine {
public:
    using Notice = std::function<void(const std::string&)>;

    ComputeEngine() = default;  // the CPU
    // The GPU stages on `context` (current on the calling thread), with their memory budget.
    static Expected<ComputeEngine> onGpu(gpu::Context& context, const fit::GpuFitOptions& options = {});

    bool gpu() const { return m_gpu != nullptr; }
    const char* deviceName() const { return gpu() ? "gpu" : "cpu"; }
    const fit::GpuFitOptions& gpuOptions() const { return m_options; }
    GpuStages* gpuStages() { return m_gpu.get(); }

    // One photo's samples; *onGpu says where they were projected.
    Expected<samples::PhotoSamples> project(const model::Mesh& mesh, const model::Camera& camera,
                                            const Eigen::Vector3d& light, const cv::Mat& photo, int photoId,
                                            const samples::ProjectionOptions& options, const Job& job,
                                            samples::ProjectionStats* counts, bool* onGpu, const Notice& notice);
    // The accumulators rebuilt from every photo of the store (on the CPU with `onCpu`).
    Status build(model::ReflectanceModel m, const model::Mesh& mesh, const samples::SampleStore& store,
                 samples::Moments& out, const Job& job, bool onCpu = false);
    Status build(model::ReflectanceModel m, model::FitDomain domain, const model::Mesh& mesh,
                 const samples::SampleStore& store, samples::NormalEquations& out, const Job& job, bool onCpu = false);
    // One photo's samples into the sums (sign +1) or out of them (−1). A GPU failure half way
    // leaves sums only a rebuild can mend: false then (with a notice), true when they are right.
    bool add(const model::Mesh& mesh, const samples::PhotoSamples& photo, double sign, samples::Moments& sums,
             const Job& job, const Notice& notice);
    bool add(const model::Mesh& mesh, const samples::PhotoSamples& photo, double sign, samples::NormalEquations& sums,
             const Job& job, const Notice& notice);
    // The per-vertex fit; on the GPU with the resident results when the options ask for them.
    Status fit(const samples::Moments& sums, const fit::FitOptions& options, fit::FitResult& out, const Job& job);
    Status fit(const samples::NormalEquations& sums, const fit::FitOptions& options, fit::FitResult& out, const Job& job);
    // The last polynomial fit's results on the GPU (resident), or empty.
    fit::ResidentFit residentFit() const;
    render::RenderResult render(const model::Mesh& mesh, const fit::FitResult& fit, const model::Camera& camera,
                                const Eigen::Vector3d& light, const render::RenderOptions& options, const Job& job,
                                const Notice& notice) const;
    // The suggestion's scorer (null: the CPU's) and the alignment's rasteriser.
    suggest::GpuScorer* scorer() { return m_gpu ? &m_gpu->scorer : nullptr; }
    const raster::IdRaster& idRaster() const { return m_gpu ? m_gpu->idRaster : m_cpuRaster; }

private:
    // Shared so that the engine moves cheaply; the GPU objects are deleted with the last copy
    // (on the thread whose context is current: the worker).
    std::shared_ptr<GpuStages> m_gpu;
    fit::GpuFitOptions m_options;
    raster::IdRaster m_cpuRaster;
    samples::GpuMomentsOptions accumulatorOptions() const;
};

}  // namespace relume::pipeline
