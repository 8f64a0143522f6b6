#pragma once
// Move-only owners of GL objects. Each has an empty state (constructed from NoCreate, or moved
// from) that owns nothing, so ownership logic works and is testable without a context; create()
// needs a current context and reports driver failures (out of memory) as errors.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "base/error.h"

namespace relume::gpu {

struct NoCreateT {
    explicit constexpr NoCreateT() = default;
};
inline constexpr NoCreateT NoCreate{};

// A buffer object, used as a shader storage buffer.
class Buffer {
public:
    explicit Buffer(NoCreateT) noexcept {}
    // bytes of storage, filled from data when given. Fails on GL_OUT_OF_MEMORY (the caller may
    // retry smaller) and on sizes beyond what one storage block can address.
    static Expected<Buffer> create(std::size_t bytes, const void* data = nullptr);
    ~Buffer();
    Buffer(Buffer&& other) noexcept;
    Buffer& operator=(Buffer&& other) noexcept;
    Buffer(const Buffer&) = delete;
    Buffer& operator=(const Buffer&) = delete;

    std::uint32_t id() const { return m_id; }
    std::size_t size() const { return m_size; }
    bool empty() const { return m_id == 0; }

    // Forgets the buffer without deleting it: for a context that is gone (its objects went with it).
    void release() noexcept {
        m_id = 0;
        m_size = 0;
    }

    Status upload(std::size_t offset, std::size_t bytes, const void* data);
    Status download(std::size_t offset, std::size_t bytes, void* out) const;
    // Copies bytes from another buffer on the GPU, without a round trip through the CPU.
    Status copyFrom(const Buffer& source, std::size_t sourceOffset, std::size_t offset, std::size_t bytes);
    void bindStorage(unsigned index) const;  // binding = index in the shader

private:
    std::uint32_t m_id = 0;
    std::size_t m_size = 0;
};

// A point in a context's command stream that other contexts of its share group can wait for:
// the worker inserts one after writing a buffer, a viewer waits on it before reading the buffer.
class Fence {
public:
    explicit Fence(NoCreateT) noexcept {}
    // After the commands issued so far on the current context; flushes them so that a wait on
    // another context cannot stall forever.
    static Expected<Fence> insert();
    ~Fence();
    Fence(Fence&& other) noexcept;
    Fence& operator=(Fence&& other) noexcept;
    Fence(const Fence&) = delete;
    Fence& operator=(const Fence&) = delete;

    bool empty() const { return m_sync == nullptr; }
    // Makes the current context's later commands wait for the fence (on the GPU; the CPU goes on).
    void waitOnGpu() const;
    // Blocks the calling thread until the fence is signalled, at most `timeoutSeconds`; false on timeout.
    bool waitOnCpu(double timeoutSeconds) const;
    void release() noexcept { m_sync = nullptr; }  // as Buffer::release

private:
    void* m_sync = nullptr;  // a GLsync, kept opaque: this header carries no GL types
};

// A buffer holding `bytes` of data (at least 4 bytes, so that an empty array still binds).
Expected<Buffer> uploadBuffer(const void* data, std::size_t bytes);

// A linked compute program.
class ComputeProgram {
public:
    explicit ComputeProgram(NoCreateT) noexcept {}
    // `source` is GLSL without #version; "#version 430 core" and one "#define D" line per define
    // are prepended (feature variants). A compile or link failure returns the driver's log,
    // naming the shader.
    static Expected<ComputeProgram> create(std::string_view name, std::string_view source,
                                           const std::vector<std::string>& defines = {});
    ~ComputeProgram();
    ComputeProgram(ComputeProgram&& other) noexcept;
    ComputeProgram& operator=(ComputeProgram&& other) noexcept;
    ComputeProgram(const ComputeProgram&) = delete;
    ComputeProgram& operator=(const ComputeProgram&) = delete;

    std::uint32_t id() const { return m_id; }
    bool empty() const { return m_id == 0; }
    const std::string& name() const { return m_name; }
    int localSizeX() const { return m_localSize; }

    void use() const;
    int uniform(const char* name) const;  // -1 when the shader has none by that name
    void set(const char* name, std::uint32_t v) const;
    void set(const char* name, int v) const;
    void set(const char* name, float v) const;
    void set(const char* name, double v) const;

    // Runs `items` invocations (1-D over the work-group size), spread over two dispatch axes so
    // that no axis exceeds the 65535-group limit; shaders index with dispatchIndex() (common.glsl)
    // and return when it is ≥ the count they are given. Waits for storage writes to be visible.
    void dispatch(std::size_t items) const;

private:
    std::uint32_t m_id = 0;
    std::string m_name;
    int m_localSize = 1;
};

// Work-group counts for `items` invocations of groups of `groupSize`: x ≤ 65535, x · y ≥ groups.
struct DispatchSize {
    std::uint32_t x = 0, y = 0;
};
DispatchSize dispatchSize(std::size_t items, std::uint32_t groupSize);

}  // namespace relume::gpu
