#pragma once
// The projection of a photo on the GPU: the twin of samples::projectPhoto. The camera depth map
// and the shadow map are rasterised by a compute shader (shaders/rasterize_depth.comp) with the
// CPU rasteriser's edge tests and arithmetic, into order-preserving bits with an atomic max, so
// they equal the CPU's maps; then one invocation per vertex (shaders/project_photo.comp) runs
// projectPhoto's tests and bilinear sample. The colour correction, the 16-bit quantisation and
// the assembly of the samples are the CPU's own code (projection::finishSample, assemble).
//
// The mesh stays on the GPU between photos: uploaded again when another mesh object is given or
// its arrays were reallocated or resized (a mesh edited in place keeping its arrays needs a new
// projector). A photo must fit one storage block of the driver (a 24 MP photo takes 288 MB as
// float RGB): larger photos are refused with a message, and the caller projects them on the CPU.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "base/error.h"
#include "base/job.h"
#include "gpu/context.h"
#include "gpu/gl_objects.h"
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
    GpuProjector(gpu::Context& context, gpu::ComputeProgram rasterize, gpu::ComputeProgram project)
        : m_context(&context), m_rasterize(std::move(rasterize)), m_project(std::move(project)) {}
    Status uploadMesh(const model::Mesh& mesh);
    // Rasterises screen vertices into `depth` (width × height ordered bits).
    Status rasterize(const std::vector<raster::ScreenVertex>& vertices, int width, int height, float slack,
                     gpu::Buffer& depth);

    gpu::Context* m_context;
    gpu::ComputeProgram m_rasterize, m_project;
    // The resident mesh and what identifies it.
    const model::Mesh* m_mesh = nullptr;
    const void* m_positionsData = nullptr;
    std::size_t m_vertices = 0, m_triangles = 0;
    gpu::Buffer m_positions{gpu::NoCreate}, m_normals{gpu::NoCreate}, m_triangleBuffer{gpu::NoCreate};
};

}  // namespace relume::samples
