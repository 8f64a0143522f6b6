#include "gl/gl_error_probe.h"

#include <epoxy/gl.h>

#include <iostream>

#include "base/log.h"

namespace relume::test {

std::vector<std::string> logLinesOfAGlError() {
    std::vector<std::string> lines;
    log::setSink([&](log::Level, const std::string& message) { lines.push_back(message); });
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0x7FFFFFF0u);  // GL_INVALID_OPERATION in the core profile
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    while (glGetError() != GL_NO_ERROR) {
    }
    // Back to the default: warnings and errors on stderr.
    log::setSink([](log::Level level, const std::string& message) {
        if (level >= log::Level::Warning) std::cerr << message << "\n";
    });
    return lines;
}

}  // namespace relume::test
