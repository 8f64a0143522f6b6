#pragma once
// Robust photometric stereo: per-pixel normals and albedo from photos of a fixed camera under
// known directional lights. Frame: the lights and the normals are in the RTI/.lp camera frame
// (x right, y up, z towards the camera). Robust to shadows and highlights by trimming: per pixel,
// the darkest and the brightest observations are left out before the Lambertian least squares.
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "base/error.h"
#include "base/job.h"

namespace relume::relief {

struct PhotometricStereoOptions {
    double dropDarkest = 0.25;    // fraction of each pixel's observations ignored as shadowed
    double dropBrightest = 0.10;  // fraction ignored as highlights
    int minObservations = 3;      // after trimming; fewer leaves the pixel invalid
};

struct NormalMap {
    cv::Mat normals;  // CV_32FC3, unit, lp frame; (0,0,1) where invalid
    cv::Mat albedo;   // CV_32FC3, linear RGB (Lambertian albedo per channel)
    cv::Mat valid;    // CV_8U, 255 where the estimate is usable
};

// images: linear RGB CV_32FC3, all the same size; lights: unit, lp frame, one per image.
// Fails with a clear message on fewer than 3 images, size mismatch or degenerate (coplanar) lights.
Expected<NormalMap> estimateNormals(const std::vector<cv::Mat>& images,
                                    const std::vector<Eigen::Vector3d>& lights,
                                    const PhotometricStereoOptions& options = {},
                                    const Job& job = Job::quiet());

}  // namespace relume::relief
