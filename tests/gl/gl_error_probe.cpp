#include "gl/gl_error_probe.h"

#include <epoxy/gl.h>

#include <iostream>

namespace relume::test {

LogCapture::LogCapture() {
    log::setSink([this](log::Level level, const std::string& message) {
        if (level >= log::Level::Warning) m_warnings.push_back(message);
    });
}

LogCapture::~LogCapture() {
    log::setSink([](log::Level level, const std::string& message) {
        if (level >= log::Level::Warning) std::cerr << message << "\n";
    });
}

std::vector<std::string> warningsOfAGlError() {
    const LogCapture capture;
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0x7FFFFFF0u);  // GL_INVALID_OPERATION in the core profile
    glBindBuffer(GL_SHADER_STORAGE_BUFFER, 0);
    while (glGetError() != GL_NO_ERROR) {
    }
    return capture.warnings();
}

}  // namespace relume::test
