#pragma once
// Mesh input through OpenMesh: PLY (ascii/binary), OBJ, OFF, STL. Normals come from the file when
// it has them, otherwise they are computed (area-weighted). Problems that do not stop the work
// (degenerate faces, unreferenced vertices) are reported, not hidden.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "model/mesh.h"

namespace relume::io {

struct MeshReport {
    bool normalsFromFile = false;
    std::size_t degenerateFaces = 0;       // zero-area triangles (kept; they cover no pixel)
    std::size_t unreferencedVertices = 0;  // on no face (kept; always unobserved)
    std::size_t nonManifoldCopies = 0;     // vertex copies the reader made, folded back
    std::vector<std::string> notes() const;
};

struct LoadedMesh {
    model::Mesh mesh;
    MeshReport report;
};

// Fails (naming the file) when it is missing, unreadable, corrupt, has no faces, or holds
// non-finite coordinates.
Expected<LoadedMesh> loadMesh(const std::filesystem::path& path);

// The vertex count the file declares (PLY, OFF) or lists (OBJ); nullopt for STL or when unknown.
std::optional<std::size_t> declaredVertexCount(const std::filesystem::path& path);

// For an OBJ with `vertices` vertices: the first face corner that names no vertex ("line 7: face
// index 99999 is out of range ..."), or empty when every index is valid (and for other formats).
std::string badObjFaceIndex(const std::filesystem::path& path, std::size_t vertices);

bool isSupportedMeshExtension(const std::filesystem::path& path);

}  // namespace relume::io
