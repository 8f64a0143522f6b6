#pragma once
// Photos whose cameras are already aligned to the mesh, used as its texture: a render from a new
// camera takes, at each pixel, the grey value that an aligned photo saw at the same surface point.
// Comparing a photo with such a render by mutual information compares photo with photo through
// the mesh, which pins the camera where the photos agree, i.e. where the photogrammetry or the
// earlier alignments put it. Geometric renders (normal map, occlusion) cannot do that on a scene
// mesh whose shape the photo's shading barely shows, such as a facade lit by the sky.
//
// Each photo is kept undistorted in a pyramid of resolutions (halving from a working
// resolution), each level with its own depth map for the visibility test; a render reads the
// coarsest level at least as sharp as itself, so that bilinear reads neither alias nor miss the
// cache. At a surface point the photo taken from the direction closest to the new camera's wins
// (its colours and its foreshortening are the most alike); points no photo sees stay uncovered.
#include <opencv2/core.hpp>
#include <vector>

#include "align/geometric_render.h"
#include "base/job.h"
#include "model/camera.h"
#include "model/mesh.h"
#include "raster/id_raster.h"
#include "raster/rasterizer.h"

namespace relume::align {

// The photo as the camera's pinhole would see it (itself when the camera has no distortion).
cv::Mat undistortedPhoto(const cv::Mat& photo, const model::Camera& camera);

class PhotoTexture {
public:
    // gray: the photo as taken (distorted), 8-bit, at the camera's full resolution.
    // Photos are resampled so that their longest side is at most `maxSide`.
    void add(const model::Mesh& mesh, const model::Camera& camera, const cv::Mat& gray, int threads,
             int maxSide = 1536);
    bool empty() const { return m_photos.empty(); }
    std::size_t size() const { return m_photos.size(); }

    // The mesh seen by `camera` (as a pinhole), textured by the photos; value in [0, 1].
    // raster: where the mesh is rasterised (the CPU by default).
    GeometricImage render(const model::Mesh& mesh, const model::Camera& camera, int threads,
                          const raster::IdRaster& raster = raster::IdRaster()) const;

    // The share of the mesh's pixels seen from `camera` that the photos texture: how much of what
    // this camera sees the aligned photos can compare (0 when the mesh is not in view).
    double texturedShare(const model::Mesh& mesh, const model::Camera& camera, int threads) const;

private:
    struct Level {
        model::Camera camera;  // pinhole, at this level's resolution
        cv::Mat gray;          // CV_32F in [0, 1], undistorted
        raster::DepthBuffer depth;
    };
    struct Photo {
        std::vector<Level> levels;  // finest first
        const Level& sharpAs(double focal) const;  // the coarsest level whose focal is ≥ focal
    };
    std::vector<Photo> m_photos;
};

}  // namespace relume::align
