#pragma once
// Export of the fitted model as glTF 2.0 (docs/project-format.md "glTF output"): one mesh of triangles with
// POSITION, NORMAL and COLOR_0 (a preview: the model lit and seen along the normal, linear RGB,
// so that any glTF viewer shows the object), and custom attributes that carry the model:
// `_RELUME_COEFFS_<k>` (VEC4 float; float i of a vertex's coefficients, in the order of
// `extras.relume.coefficients`, is component i % 4 of attribute i / 4, the last one padded with
// zeros), for models read in the local frame `_RELUME_TANGENT` and `_RELUME_FRAME_NORMAL` (VEC3),
// and `_RELUME_STATE`, `_RELUME_SAMPLES`, `_RELUME_BORROWED` (SCALAR float, integral values).
// `asset.extras.relume` names the model, the domain, the formula and the coefficients.
// A `.glb` path writes binary glTF; any other writes a `.gltf` with the buffer embedded.
#include <filesystem>

#include "base/error.h"
#include "io/ply_export.h"

namespace relume::io {

Status writeModelGltf(const std::filesystem::path& path, const PlyModel& data);

}  // namespace relume::io
