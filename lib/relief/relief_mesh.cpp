#include "relief/relief_mesh.h"

#include <algorithm>
#include <vector>

namespace relume::relief {

namespace {

// 0, step, 2·step, ... and always the last pixel, so the mesh covers the whole image.
std::vector<int> samplePositions(int size, int step) {
    std::vector<int> out;
    for (int i = 0; i < size; i += step) out.push_back(i);
    if (!out.empty() && out.back() != size - 1) out.push_back(size - 1);
    return out;
}

}  // namespace

Relief buildReliefMesh(const cv::Mat& heights, const cv::Mat& normals, int step) {
    CV_Assert(heights.empty() || heights.type() == CV_32F);
    const bool useNormals = !normals.empty();
    CV_Assert(!useNormals || (normals.type() == CV_32FC3 && normals.size() == heights.size()));
    step = std::max(step, 1);
    const int width = heights.cols, height = heights.rows;

    Relief relief;
    model::Camera& cam = relief.camera;
    // Far enough for a nearly orthographic view, so that relief heights barely shift the pixels.
    const double D = 100.0 * std::max(width, height);
    cam.width = width;
    cam.height = height;
    cam.fx = cam.fy = D;
    cam.cx = (width - 1) / 2.0;
    cam.cy = (height - 1) / 2.0;
    cam.R = Eigen::Matrix3d::Identity();
    cam.t = Eigen::Vector3d(0, 0, D);
    if (heights.empty()) return relief;

    const std::vector<int> us = samplePositions(width, step), vs = samplePositions(height, step);
    const int nu = static_cast<int>(us.size()), nv = static_cast<int>(vs.size());
    model::Mesh& mesh = relief.mesh;
    mesh.positions.reserve(static_cast<std::size_t>(nu) * nv);
    if (useNormals) mesh.normals.reserve(mesh.positions.capacity());
    for (int v : vs) {
        const float* h = heights.ptr<float>(v);
        const cv::Vec3f* n = useNormals ? normals.ptr<cv::Vec3f>(v) : nullptr;
        for (int u : us) {
            // Camera depth D − h; scaling X, Y by (D − h)/D keeps the vertex on its pixel's ray.
            const double depthScale = (D - h[u]) / D;
            mesh.positions.emplace_back(static_cast<float>((u - cam.cx) * depthScale),
                                        static_cast<float>((v - cam.cy) * depthScale), -h[u]);
            if (useNormals) {
                // lp (x right, y up, z to the camera) → OpenCV camera = world (y down, z away).
                model::Vec3f w(n[u][0], -n[u][1], -n[u][2]);
                const float len = w.norm();
                mesh.normals.push_back(len > 0 ? model::Vec3f(w / len) : model::Vec3f(0, 0, -1));
            }
        }
    }

    // Vertex (u, v) sits at world (+x, +y) ≈ (right, down). The order (u,v), (u,v+1), (u+1,v) has
    // (down) × (right) = −z as its face normal, i.e. towards the camera at (0, 0, −D).
    if (nu >= 2 && nv >= 2) mesh.triangles.reserve(2 * static_cast<std::size_t>(nu - 1) * (nv - 1));
    for (int j = 0; j + 1 < nv; ++j) {
        for (int i = 0; i + 1 < nu; ++i) {
            const auto i00 = static_cast<std::uint32_t>(j * nu + i);
            const auto i10 = i00 + 1;  // next column
            const auto i01 = i00 + static_cast<std::uint32_t>(nu);  // next row
            const auto i11 = i01 + 1;
            mesh.triangles.push_back({i00, i01, i10});
            mesh.triangles.push_back({i10, i01, i11});
        }
    }
    if (!useNormals) model::computeAreaWeightedNormals(mesh);
    return relief;
}

}  // namespace relume::relief
