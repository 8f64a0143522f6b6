#pragma once
// The GLSL sources of shaders/, embedded into the binary at build time. With the environment
// variable RELUME_SHADER_DIR set, they are read from that folder instead (edit, rerun, no
// rebuild). Lines `#include "name.glsl"` are replaced by that shader's text.
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"
#include "gpu/gl_objects.h"

namespace relume::gpu {

Expected<std::string> shaderSource(std::string_view name);
// shaderSource + ComputeProgram::create; errors name the shader and carry the driver's log.
Expected<ComputeProgram> loadComputeProgram(std::string_view name, const std::vector<std::string>& defines = {});

}  // namespace relume::gpu
