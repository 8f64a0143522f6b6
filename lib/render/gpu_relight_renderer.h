#pragma once
// The relighting renderer on the GPU: the twin of render::renderRelit (compute shaders: the
// triangle-id pass of raster/gpu_rasterizer.h, the shadow map, then shaders/render_relit.comp per
// pixel with the models of shaders/reflectance.glsl). Every model and domain; the same surface
// hit (the pixel's ray through the lens, undistorted by OpenCV on the CPU, against the triangle
// the id pass found), the same interpolation over observed vertices, shadow test and decoding.
// The mesh stays on the GPU between renders (raster::GpuMesh).
#include <Eigen/Core>

#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"
#include "fit/gpu_fitter.h"
#include "gpu/gl_objects.h"
#include "raster/gpu_rasterizer.h"
#include "render/relight_renderer.h"

namespace relume::render {

// A render left on the GPU (renderOnGpu): per pixel of the camera's image, row by row from the top,
// linear RGB and alpha as four floats (`colour`), and 1 where the pixel's face is modelled
// (`modelled`, one uint). A viewer draws `colour` without reading it back.
struct GpuFrame {
    gpu::Buffer colour{gpu::NoCreate}, modelled{gpu::NoCreate};
    int width = 0, height = 0;
};

class GpuRelightRenderer {
public:
    static Expected<GpuRelightRenderer> create(gpu::Context& context);

    // With `resident` (fit::GpuFitter::residentFit of this fit), the coefficients and states are
    // read from the GPU fitter's buffers, without a round trip through the CPU; `fit` then only
    // gives the model and the domain.
    Expected<RenderResult> render(const model::Mesh& mesh, const fit::FitResult& fit, const model::Camera& camera,
                                  const Eigen::Vector3d& light, const RenderOptions& options = {},
                                  const Job& job = Job::quiet(), const fit::ResidentFit* resident = nullptr);
    // The same render, left on the GPU (the viewer's path; render() reads it back).
    Expected<GpuFrame> renderOnGpu(const model::Mesh& mesh, const fit::FitResult& fit, const model::Camera& camera,
                                   const Eigen::Vector3d& light, const RenderOptions& options = {},
                                   const Job& job = Job::quiet(), const fit::ResidentFit* resident = nullptr);

private:
    GpuRelightRenderer(gpu::Context& context, raster::GpuRasterizer rasterizer, gpu::ComputeProgram shade)
        : m_context(&context), m_rasterizer(std::move(rasterizer)), m_shade(std::move(shade)) {}

    gpu::Context* m_context;
    raster::GpuRasterizer m_rasterizer;
    gpu::ComputeProgram m_shade;
    raster::GpuMesh m_mesh;
};

}  // namespace relume::render
