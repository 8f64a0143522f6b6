#include "synth/shapes.h"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>

namespace relume::synth {

model::Mesh makeIcosphere(int subdivisions, float radius, const Eigen::Vector3f& center) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<Eigen::Vector3f> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                      {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                      {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v) p.normalize();
    std::vector<model::Triangle> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                      {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                      {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                      {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (int s = 0; s < subdivisions; ++s) {
        std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoints;
        auto mid = [&](std::uint32_t a, std::uint32_t b) {
            const auto key = std::minmax(a, b);
            const auto it = midpoints.find(key);
            if (it != midpoints.end()) return it->second;
            v.push_back((v[a] + v[b]).normalized());
            const auto id = static_cast<std::uint32_t>(v.size() - 1);
            midpoints[key] = id;
            return id;
        };
        std::vector<model::Triangle> next;
        next.reserve(f.size() * 4);
        for (const auto& tri : f) {
            const auto a = mid(tri[0], tri[1]), b = mid(tri[1], tri[2]), c = mid(tri[2], tri[0]);
            next.push_back({tri[0], a, c});
            next.push_back({tri[1], b, a});
            next.push_back({tri[2], c, b});
            next.push_back({a, b, c});
        }
        f = std::move(next);
    }
    model::Mesh m;
    m.normals = v;
    m.positions.reserve(v.size());
    for (const auto& p : v) m.positions.push_back(center + radius * p);
    m.triangles = std::move(f);
    return m;
}

model::Mesh makeWavyGrid(int cols, int rows, float amplitude) {
    model::Mesh m;
    m.positions.reserve(static_cast<std::size_t>(cols) * rows);
    for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c) {
            const float x = -1.0f + 2.0f * c / (cols - 1), y = 1.0f - 2.0f * r / (rows - 1);
            const float z = amplitude * std::sin(3.0f * x) * std::cos(2.0f * y);
            m.positions.emplace_back(x, y, z);
        }
    for (int r = 0; r + 1 < rows; ++r)
        for (int c = 0; c + 1 < cols; ++c) {
            const auto i = static_cast<std::uint32_t>(r * cols + c);
            const auto right = i + 1, down = i + static_cast<std::uint32_t>(cols);
            m.triangles.push_back({i, down, right});
            m.triangles.push_back({right, down, down + 1});
        }
    model::computeAreaWeightedNormals(m);
    return m;
}

model::Camera lookAtCamera(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                           const Eigen::Vector3d& up, int width, int height, double fovYDeg) {
    const Eigen::Vector3d z = (target - eye).normalized();
    const Eigen::Vector3d x = (-up).cross(z).normalized();  // image right (x = y × z)
    const Eigen::Vector3d y = z.cross(x);                    // image down
    model::Camera c;
    c.width = width;
    c.height = height;
    c.R.row(0) = x.transpose();
    c.R.row(1) = y.transpose();
    c.R.row(2) = z.transpose();
    c.t = -c.R * eye;
    c.fy = 0.5 * height / std::tan(0.5 * fovYDeg * std::numbers::pi / 180.0);
    c.fx = c.fy;
    c.cx = (width - 1) / 2.0;
    c.cy = (height - 1) / 2.0;
    return c;
}

model::Camera frameMesh(const model::Mesh& mesh, const Eigen::Vector3d& from,
                        const Eigen::Vector3d& up, int width, int height, double fovYDeg,
                        double fill) {
    const auto b = model::bounds(mesh);
    const Eigen::Vector3d target = b.center().cast<double>();
    const double radius = 0.5 * b.diagonal();
    const double halfFov = 0.5 * fovYDeg * std::numbers::pi / 180.0;
    const double distance = radius / std::sin(halfFov * fill);
    return lookAtCamera(target + from.normalized() * distance, target, up, width, height, fovYDeg);
}

}  // namespace relume::synth
