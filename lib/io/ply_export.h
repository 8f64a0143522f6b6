#pragma once
// Export of the fitted model as binary little-endian PLY (docs/project-format.md "PLY output"): per vertex
// `x y z nx ny nz`, for models read in the local frame its tangent `tx ty tz` and z axis
// `relume_frame_nx relume_frame_ny relume_frame_nz` (the normal, or the view axis), the model's
// coefficients (float, model::coefficientNames: `relume_r0..relume_b3` for the polynomial
// models), `relume_state` (uchar: 0 unobserved, 1 under-determined, 2 fitted), `relume_samples`
// (ushort), then the faces; the header says `comment relume model <name>`, the domain and the
// formula. The learned model's basis (model/learned_basis.h) follows the faces as the element
// `relume_basis`: one row per grid node (node j G + i), properties `relume_basis_p0..` (one per
// light function), the grid size in `comment relume basis_grid G`.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"
#include "model/mesh.h"
#include "model/reflectance.h"

namespace relume::io {

struct PlyModel {
    const model::Mesh& mesh;
    model::ReflectanceModel model;
    model::FitDomain domain = model::FitDomain::Linear;
    const std::vector<model::Coefficients>& coefficients;
    const std::vector<std::uint8_t>& state;
    const std::vector<std::uint16_t>& samples;
    std::vector<std::string> comments;  // extra header comments (one line each)
    const std::vector<std::uint16_t>* borrowed = nullptr;  // per vertex, of `samples`; null: none
    const model::LearnedBasis* learned = nullptr;  // the learned model's basis
};

Status writeModelPly(const std::filesystem::path& path, const PlyModel& data);

// The mesh alone (positions, normals, faces), same layout: for generated meshes (reliefs, tests).
// Written directly, not through OpenMesh, whose topology checks would drop non-manifold faces.
Status writeMeshPly(const std::filesystem::path& path, const model::Mesh& mesh);

}  // namespace relume::io
