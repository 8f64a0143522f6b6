#include "model/mesh.h"

#include <algorithm>
#include <limits>

namespace relume::model {

Bounds bounds(const Mesh& mesh) {
    Bounds b{Vec3f::Constant(std::numeric_limits<float>::max()),
             Vec3f::Constant(std::numeric_limits<float>::lowest())};
    for (const auto& p : mesh.positions) {
        b.min = b.min.cwiseMin(p);
        b.max = b.max.cwiseMax(p);
    }
    if (mesh.positions.empty()) b = {Vec3f::Zero(), Vec3f::Zero()};
    return b;
}

VertexRings vertexRings(const Mesh& mesh) {
    // Each triangle gives every corner its two other corners; rows are then sorted and deduplicated.
    const std::size_t n = mesh.vertexCount();
    std::vector<std::uint32_t> degree(n + 1, 0);
    for (const auto& t : mesh.triangles)
        for (auto v : t) degree[v] += 2;
    std::vector<std::uint32_t> start(n + 1, 0);
    for (std::size_t v = 0; v < n; ++v) start[v + 1] = start[v] + degree[v];
    std::vector<std::uint32_t> all(start[n]);
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (const auto& t : mesh.triangles)
        for (int k = 0; k < 3; ++k) {
            all[fill[t[k]]++] = t[(k + 1) % 3];
            all[fill[t[k]]++] = t[(k + 2) % 3];
        }
    VertexRings r;
    r.offsets.assign(n + 1, 0);
    r.neighbours.reserve(all.size() / 2);
    for (std::size_t v = 0; v < n; ++v) {
        auto b = all.begin() + start[v], e = all.begin() + start[v + 1];
        std::sort(b, e);
        e = std::unique(b, e);
        for (auto it = b; it != e; ++it)
            if (*it != v) r.neighbours.push_back(*it);
        r.offsets[v + 1] = static_cast<std::uint32_t>(r.neighbours.size());
    }
    return r;
}

void computeAreaWeightedNormals(Mesh& mesh) {
    mesh.normals.assign(mesh.positions.size(), Vec3f::Zero());
    for (const auto& t : mesh.triangles) {
        const Vec3f& a = mesh.positions[t[0]];
        const Vec3f n = (mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a);  // 2 × area
        for (auto v : t) mesh.normals[v] += n;
    }
    for (auto& n : mesh.normals) {
        const float len = n.norm();
        if (len > 0) n /= len;
    }
}

}  // namespace relume::model
