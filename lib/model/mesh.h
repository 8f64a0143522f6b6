#pragma once
// A triangle mesh as plain arrays. Frame: the mesh's own world coordinates, never rescaled
// (usually millimetres or metres, whatever the scan used). Normals are unit length.
#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products wherever meshes are used
#include <array>
#include <cstdint>
#include <vector>

namespace relume::model {

using Vec3f = Eigen::Vector3f;
using Triangle = std::array<std::uint32_t, 3>;

struct Mesh {
    std::vector<Vec3f> positions;
    std::vector<Vec3f> normals;  // one per position
    std::vector<Triangle> triangles;
    // The z axis of each vertex's basis frame (model/reflectance.h), when it is not the normal
    // (Settings::frame); empty: the normals. Derived from the project, never stored in mesh files.
    std::vector<Vec3f> frameNormals;

    std::size_t vertexCount() const { return positions.size(); }
    const Vec3f& frameNormal(std::size_t v) const { return frameNormals.empty() ? normals[v] : frameNormals[v]; }
};

struct Bounds {
    Vec3f min, max;
    Vec3f center() const { return (min + max) * 0.5f; }
    float diagonal() const { return (max - min).norm(); }
};

Bounds bounds(const Mesh& mesh);

// The 1-ring of every vertex (the vertices that share an edge with it), in compressed rows:
// vertex v's neighbours are neighbours[offsets[v] .. offsets[v + 1]), sorted, without repeats.
struct VertexRings {
    std::vector<std::uint32_t> offsets, neighbours;
    const std::uint32_t* begin(std::size_t v) const { return neighbours.data() + offsets[v]; }
    const std::uint32_t* end(std::size_t v) const { return neighbours.data() + offsets[v + 1]; }
};

VertexRings vertexRings(const Mesh& mesh);

// Area-weighted vertex normals (the sum of the unnormalised face normals around each vertex).
// Vertices on no face keep a zero normal.
void computeAreaWeightedNormals(Mesh& mesh);

}  // namespace relume::model
