#include <epoxy/gl.h>

#include <cstdlib>

#include "base/log.h"
#include "gpu/context.h"

namespace relume::gpu {
namespace {

// GL_NVX_gpu_memory_info and GL_ATI_meminfo, in KiB.
constexpr GLenum kNvxTotalMemory = 0x9048;
constexpr GLenum kAtiVboFreeMemory = 0x87FB;

std::string text(GLenum name) {
    const auto* s = reinterpret_cast<const char*>(glGetString(name));
    return s ? s : "";
}

void GLAPIENTRY debugMessage(GLenum source, GLenum type, GLuint, GLenum severity, GLsizei, const GLchar* message,
                             const void*) {
    static const bool verbose = std::getenv("RELUME_GL_DEBUG") != nullptr;
    // Compiler messages come back with the error of the compile that caused them.
    const bool important = source != GL_DEBUG_SOURCE_SHADER_COMPILER &&
                           (type == GL_DEBUG_TYPE_ERROR || severity == GL_DEBUG_SEVERITY_HIGH);
    if (important) log::warning(std::string("GL: ") + message);
    else if (verbose) log::info(std::string("GL: ") + message);
}

}  // namespace

std::string DeviceInfo::describe() const {
    std::string d = renderer + " (" + vendor + ", OpenGL " + version + ")";
    if (memoryBytes > 0) d += ", " + std::to_string(memoryBytes >> 20) + " MiB";
    if (software) d += ", software renderer";
    return d;
}

std::size_t DeviceInfo::defaultMemoryBudget() const {
    return memoryBytes > 0 ? static_cast<std::size_t>(memoryBytes / 4) : std::size_t{512} << 20;
}

void Context::routeDebugOutput() {
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(debugMessage, nullptr);
}

void Context::readInfo(std::string platform) {
    m_info.platform = std::move(platform);
    m_info.vendor = text(GL_VENDOR);
    m_info.renderer = text(GL_RENDERER);
    m_info.version = text(GL_VERSION);
    for (const char* soft : {"llvmpipe", "softpipe", "swrast", "SwiftShader"})
        if (m_info.renderer.find(soft) != std::string::npos) m_info.software = true;
    GLint64 block = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &block);
    m_info.maxStorageBlockBytes = block;
    for (GLuint axis = 0; axis < 3; ++axis) glGetIntegeri_v(GL_MAX_COMPUTE_WORK_GROUP_COUNT, axis, &m_info.maxWorkGroupCount[axis]);
    glGetIntegerv(GL_MAX_COMPUTE_WORK_GROUP_INVOCATIONS, &m_info.maxWorkGroupInvocations);
    GLint kib = 0;
    if (epoxy_has_gl_extension("GL_NVX_gpu_memory_info")) glGetIntegerv(kNvxTotalMemory, &kib);
    else if (epoxy_has_gl_extension("GL_ATI_meminfo")) {
        GLint info[4] = {};
        glGetIntegerv(kAtiVboFreeMemory, info);
        kib = info[0];
    }
    m_info.memoryBytes = static_cast<std::int64_t>(kib) * 1024;
    while (glGetError() != GL_NO_ERROR) {
    }
}

}  // namespace relume::gpu
