#pragma once
// Meshes made in code for synthetic scenes, tests and benchmarks.
#include "model/camera.h"
#include "model/mesh.h"

namespace relume::synth {

// An icosphere: 20 · 4^subdivisions faces, exact unit normals.
model::Mesh makeIcosphere(int subdivisions, float radius = 1.0f,
                          const Eigen::Vector3f& center = Eigen::Vector3f::Zero());

// A height field z = h(x, y) over [-1, 1]² with cols × rows vertices, facing +z.
model::Mesh makeWavyGrid(int cols, int rows, float amplitude = 0.1f);

// A camera at `eye` looking at `target` with image y pointing along −up.
model::Camera lookAtCamera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                           const Eigen::Vector3d& up, int width, int height, double fovYDeg);

// A camera framing the mesh from direction `from` (unit, world), so that the bounding sphere
// fills `fill` of the image height.
model::Camera frameMesh(const model::Mesh& mesh, const Eigen::Vector3d& from,
                        const Eigen::Vector3d& up, int width, int height, double fovYDeg,
                        double fill = 0.8);

}  // namespace relume::synth
