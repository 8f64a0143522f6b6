#pragma once
// Integration of a normal map into a height field (Frankot–Chellappa, least squares in the
// Fourier domain with OpenCV's DFT). Heights are in pixel units, positive towards the camera;
// normals in the lp frame (x right, y up, z towards the camera), image rows go down.
#include <opencv2/core.hpp>

namespace relume::relief {

// normals: CV_32FC3 unit; valid: CV_8U mask (invalid pixels get zero gradient). Returns CV_32F
// heights with zero mean over the valid pixels.
cv::Mat integrateNormals(const cv::Mat& normals, const cv::Mat& valid);

}  // namespace relume::relief
