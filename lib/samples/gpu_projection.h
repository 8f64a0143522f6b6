#pragma once
// The projection of a photo on the GPU: the twin of samples::projectPhoto. The camera depth map
// and the shadow map are rasterised on the GPU equal to the CPU's (raster/gpu_rasterizer.h); then one invocation per vertex (shaders/project_photo.comp) runs
// projectPhoto's tests and bilinear sample. The colour correction, the 16-bit quantisation and
// the assembly of the samples are the CPU's own code (projection::finishSample, assemble).
//
// The mesh stays on the GPU between photos (raster::GpuMesh). The photo goes up as float RGB (a
// 24 MP photo takes 288 MB); one larger than the driver's storage block goes in bands of rows, one
// dispatch each.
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

    // A smaller band size than the driver's storage block (tests; 0: the driver's).
    void limitPhotoBand(std::size_t bytes) { m_bandLimit = bytes; }
    int lastBands() const { return m_lastBands; }  // dispatches the last photo took

private:
    GpuProjector(gpu::Context& context, raster::GpuRasterizer rasterizer, gpu::ComputeProgram project)
        : m_context(&context), m_rasterizer(std::move(rasterizer)), m_project(std::move(project)) {}

    gpu::Context* m_context;
    raster::GpuRasterizer m_rasterizer;
    gpu::ComputeProgram m_project;
    raster::GpuMesh m_mesh;  // resident between photos
    std::size_t m_bandLimit = 0;
    int m_lastBands = 0;
};

}  // namespace relume::samples
