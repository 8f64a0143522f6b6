#pragma once
// The projection of a photo on the GPU: the twin of samples::projectPhoto. The camera depth map
// and the shadow map are rasterised on the GPU equal to the CPU's (raster/gpu_rasterizer.h); then one invocation per vertex (shaders/project_photo.comp) runs
// projectPhoto's tests and bilinear sample. The colour correction, the 16-bit quantisation and
// the assembly of the samples are the CPU's own code (projection::finishSample, assemble).
//
// The mesh stays on the GPU between photos (raster::GpuMesh). A photo must fit one storage block of the driver (a 24 MP photo takes 288 MB as
// float RGB): larger photos are refused with a message, and the caller projects them on the CPU.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
#include "raster/gpu_rasterizer.h"
#include "samples/projection.h"

namespace relume::samples {

class GpuProjector {
public:
    static Expected<GpuProjector> create(gpu::Context& context);

    // As projectPhoto, on the GPU.
    Expected<PhotoSamples> project(const model::Mesh& mesh, const model::Camera& camera, const Eigen::Vector3d& light,
                                   const cv::Mat& photo, int photoId, const ProjectionOptions& options,
                                   const Job& job = Job::quiet(), ProjectionStats* stats = nullptr);

private:
    GpuProjector(gpu::Context& context, raster::GpuRasterizer rasterizer, gpu::ComputeProgram project)
        : m_context(&context), m_rasterizer(std::move(rasterizer)), m_project(std::move(project)) {}

    gpu::Context* m_context;
    raster::GpuRasterizer m_rasterizer;
    gpu::ComputeProgram m_project;
    raster::GpuMesh m_mesh;  // resident between photos
};

}  // namespace relume::samples
