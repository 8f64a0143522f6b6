#include <epoxy/gl.h>

#include <algorithm>
#include <utility>

#include "gpu/gl_objects.h"

namespace relume::gpu {
namespace {

std::string glErrorText(GLenum e) {
    switch (e) {
        case GL_OUT_OF_MEMORY: return "out of GPU memory";
        case GL_INVALID_VALUE: return "invalid value";
        case GL_INVALID_OPERATION: return "invalid operation";
        default: return "GL error " + std::to_string(e);
    }
}

void clearErrors() {
    while (glGetError() != GL_NO_ERROR) {
    }
}

std::string shaderLog(GLuint shader) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    return log;
}

std::string programLog(GLuint program) {
    GLint length = 0;
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    while (!log.empty() && (log.back() == '\0' || log.back() == '\n')) log.pop_back();
    return log;
}

}  // namespace

DispatchSize dispatchSize(std::size_t items, std::uint32_t groupSize) {
    const std::size_t groups = (items + groupSize - 1) / groupSize;
    if (groups == 0) return {};
    const std::size_t x = std::min<std::size_t>(groups, 65535);
    return {static_cast<std::uint32_t>(x), static_cast<std::uint32_t>((groups + x - 1) / x)};
}

// ---- Buffer ----

Expected<Buffer> Buffer::create(std::size_t bytes, const void* data) {
    GLint64 maxBlock = 0;
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &maxBlock);
    if (maxBlock > 0 && bytes > static_cast<std::size_t>(maxBlock))
        return fail("a GPU buffer of " + std::to_string(bytes >> 20) + " MiB exceeds the driver's storage block limit of " +
                    std::to_string(maxBlock >> 20) + " MiB");
    clearErrors();
    Buffer b(NoCreate);
    glCreateBuffers(1, &b.m_id);
    glNamedBufferData(b.m_id, static_cast<GLsizeiptr>(std::max<std::size_t>(bytes, 4)), data, GL_DYNAMIC_DRAW);
    if (const GLenum e = glGetError(); e != GL_NO_ERROR)
        return fail("cannot allocate a GPU buffer of " + std::to_string(bytes >> 20) + " MiB: " + glErrorText(e));
    b.m_size = bytes;
    return b;
}

Expected<Buffer> uploadBuffer(const void* data, std::size_t bytes) {
    return Buffer::create(std::max<std::size_t>(bytes, 4), bytes ? data : nullptr);
}

Expected<Fence> Fence::insert() {
    Fence f(NoCreate);
    f.m_sync = glFenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
    if (!f.m_sync) return fail(ErrorCode::GpuUnavailable, "the GPU gives no fence (glFenceSync failed)");
    glFlush();
    return f;
}

Fence::~Fence() {
    if (m_sync) glDeleteSync(static_cast<GLsync>(m_sync));
}

Fence::Fence(Fence&& other) noexcept : m_sync(std::exchange(other.m_sync, nullptr)) {}

Fence& Fence::operator=(Fence&& other) noexcept {
    if (this != &other) {
        if (m_sync) glDeleteSync(static_cast<GLsync>(m_sync));
        m_sync = std::exchange(other.m_sync, nullptr);
    }
    return *this;
}

void Fence::waitOnGpu() const {
    if (m_sync) glWaitSync(static_cast<GLsync>(m_sync), 0, GL_TIMEOUT_IGNORED);
}

bool Fence::waitOnCpu(double timeoutSeconds) const {
    if (!m_sync) return true;
    const auto ns = static_cast<GLuint64>(std::max(0.0, timeoutSeconds) * 1e9);
    const GLenum r = glClientWaitSync(static_cast<GLsync>(m_sync), GL_SYNC_FLUSH_COMMANDS_BIT, ns);
    return r == GL_ALREADY_SIGNALED || r == GL_CONDITION_SATISFIED;
}

Buffer::~Buffer() {
    if (m_id) glDeleteBuffers(1, &m_id);
}

Buffer::Buffer(Buffer&& other) noexcept : m_id(std::exchange(other.m_id, 0)), m_size(std::exchange(other.m_size, 0)) {}

Buffer& Buffer::operator=(Buffer&& other) noexcept {
    if (this != &other) {
        if (m_id) glDeleteBuffers(1, &m_id);
        m_id = std::exchange(other.m_id, 0);
        m_size = std::exchange(other.m_size, 0);
    }
    return *this;
}

Status Buffer::upload(std::size_t offset, std::size_t bytes, const void* data) {
    if (offset + bytes > m_size) return fail("GPU buffer upload beyond its end");
    clearErrors();
    glNamedBufferSubData(m_id, static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes), data);
    if (const GLenum e = glGetError(); e != GL_NO_ERROR) return fail("GPU buffer upload failed: " + glErrorText(e));
    return {};
}

Status Buffer::download(std::size_t offset, std::size_t bytes, void* out) const {
    if (offset + bytes > m_size) return fail("GPU buffer download beyond its end");
    clearErrors();
    glGetNamedBufferSubData(m_id, static_cast<GLintptr>(offset), static_cast<GLsizeiptr>(bytes), out);
    if (const GLenum e = glGetError(); e != GL_NO_ERROR) return fail("GPU buffer download failed: " + glErrorText(e));
    return {};
}

Status Buffer::copyFrom(const Buffer& source, std::size_t sourceOffset, std::size_t offset, std::size_t bytes) {
    if (sourceOffset + bytes > source.m_size || offset + bytes > m_size) return fail("GPU buffer copy beyond an end");
    clearErrors();
    glCopyNamedBufferSubData(source.m_id, m_id, static_cast<GLintptr>(sourceOffset), static_cast<GLintptr>(offset),
                             static_cast<GLsizeiptr>(bytes));
    if (const GLenum e = glGetError(); e != GL_NO_ERROR) return fail("GPU buffer copy failed: " + glErrorText(e));
    return {};
}

void Buffer::bindStorage(unsigned index) const { glBindBufferBase(GL_SHADER_STORAGE_BUFFER, index, m_id); }

// ---- ComputeProgram ----

Expected<ComputeProgram> ComputeProgram::create(std::string_view name, std::string_view source,
                                                const std::vector<std::string>& defines) {
    std::string full = "#version 430 core\n";
    for (const auto& d : defines) full += "#define " + d + "\n";
    full += "#line 1\n";
    full += source;
    const GLuint shader = glCreateShader(GL_COMPUTE_SHADER);
    const char* text = full.c_str();
    glShaderSource(shader, 1, &text, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
        const std::string log = shaderLog(shader);
        glDeleteShader(shader);
        return fail("shader " + std::string(name) + " does not compile: " + log);
    }
    ComputeProgram p(NoCreate);
    p.m_id = glCreateProgram();
    p.m_name = std::string(name);
    glAttachShader(p.m_id, shader);
    glLinkProgram(p.m_id);
    glDeleteShader(shader);
    glGetProgramiv(p.m_id, GL_LINK_STATUS, &ok);
    if (!ok) return fail("shader " + std::string(name) + " does not link: " + programLog(p.m_id));
    GLint size[3] = {1, 1, 1};
    glGetProgramiv(p.m_id, GL_COMPUTE_WORK_GROUP_SIZE, size);
    p.m_localSize = size[0];
    return p;
}

ComputeProgram::~ComputeProgram() {
    if (m_id) glDeleteProgram(m_id);
}

ComputeProgram::ComputeProgram(ComputeProgram&& other) noexcept
    : m_id(std::exchange(other.m_id, 0)), m_name(std::move(other.m_name)), m_localSize(other.m_localSize) {}

ComputeProgram& ComputeProgram::operator=(ComputeProgram&& other) noexcept {
    if (this != &other) {
        if (m_id) glDeleteProgram(m_id);
        m_id = std::exchange(other.m_id, 0);
        m_name = std::move(other.m_name);
        m_localSize = other.m_localSize;
    }
    return *this;
}

void ComputeProgram::use() const { glUseProgram(m_id); }
int ComputeProgram::uniform(const char* n) const { return glGetUniformLocation(m_id, n); }
void ComputeProgram::set(const char* n, std::uint32_t v) const { glProgramUniform1ui(m_id, uniform(n), v); }
void ComputeProgram::set(const char* n, int v) const { glProgramUniform1i(m_id, uniform(n), v); }
void ComputeProgram::set(const char* n, float v) const { glProgramUniform1f(m_id, uniform(n), v); }
void ComputeProgram::set(const char* n, double v) const { glProgramUniform1d(m_id, uniform(n), v); }

void ComputeProgram::dispatch(std::size_t items) const {
    const DispatchSize d = dispatchSize(items, static_cast<std::uint32_t>(m_localSize));
    if (d.x == 0) return;
    glUseProgram(m_id);
    glDispatchCompute(d.x, d.y, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
}

}  // namespace relume::gpu
