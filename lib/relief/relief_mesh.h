#pragma once
// A relief mesh from a height field: one vertex per pixel (or per `step` pixels), two triangles per
// grid cell, seen by a frontal pinhole camera. World frame = that camera's OpenCV frame shifted by
// the distance D along +z: R = I, t = (0, 0, D), fx = fy = D, cx, cy at the image centre (in
// pixels of the original image), D = 100 × the longest image side. A vertex at pixel (u, v) with
// height h (towards the camera) sits at Z = −h and X = (u − cx)(D − h)/D, Y = (v − cy)(D − h)/D,
// so that it projects exactly onto its pixel. Units: pixels of the original image.
#include <opencv2/core.hpp>

#include "model/camera.h"
#include "model/mesh.h"

namespace relume::relief {

struct Relief {
    model::Mesh mesh;
    model::Camera camera;
};

// heights: CV_32F at the image's resolution; normals (optional, CV_32FC3, lp frame) become the
// vertex normals when given, otherwise normals are computed from the mesh (area-weighted).
Relief buildReliefMesh(const cv::Mat& heights, const cv::Mat& normals, int step = 1);

}  // namespace relume::relief
