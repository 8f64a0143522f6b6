#include "model/mesh.h"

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
