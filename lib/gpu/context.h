#pragma once
// A current OpenGL 4.3+ core context, whoever made it: the headless EGL context (CLI, tests,
// benchmarks) or the studio's Qt context (app/studio/qt_gl_context.h). GPU work takes a Context& and runs on the thread
// where it is current; a context is current on one thread at a time, and contexts of one share
// group (createShared) see each other's objects, each from its own thread. Headers of this module carry no GL types, so that the modules using it stay
// free of GL headers; only their gpu_*.cpp files include epoxy.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "base/error.h"

namespace relume::gpu {

struct DeviceInfo {
    std::string vendor, renderer, version;
    std::string platform;  // "egl-surfaceless", "egl-device", "qt"
    bool software = false;  // llvmpipe, softpipe, swrast: correct but not fast
    std::int64_t maxStorageBlockBytes = 0;           // GL_MAX_SHADER_STORAGE_BLOCK_SIZE
    std::array<int, 3> maxWorkGroupCount{};          // per dispatch axis
    int maxWorkGroupInvocations = 0;
    std::int64_t memoryBytes = 0;  // dedicated memory the driver reports; 0 when it does not say

    std::string describe() const;  // "NVIDIA H100 (NVIDIA, 4.6.0 NVIDIA 550.54), 80 GiB"
    // What one GPU stage may hold at once by default: a quarter of the reported memory, else 512 MiB.
    std::size_t defaultMemoryBudget() const;
};

class Context {
public:
    virtual ~Context() = default;
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;

    // Makes the context current on the calling thread.
    virtual Status makeCurrent() = 0;
    // Releases it from the calling thread, so that another thread can make it current.
    virtual void doneCurrent() = 0;
    // A new context in this one's share group: buffers, programs and sync objects made on either
    // are seen by both. Not current anywhere when returned; make it current on the thread that
    // uses it (the viewer's, while the worker computes on this one). Fails with the driver's
    // reason when it cannot share.
    virtual Expected<std::unique_ptr<Context>> createShared() const = 0;
    const DeviceInfo& info() const { return m_info; }

protected:
    Context() = default;
    // Reads the driver's strings and limits; the context must be current.
    void readInfo(std::string platform);
    // GL debug messages to the log: errors and high severity as warnings, the rest with
    // RELUME_GL_DEBUG=1; the context must be current.
    void routeDebugOutput();
    DeviceInfo m_info;
};

// A headless context: EGL surfaceless (Mesa), then the EGL device platform (NVIDIA). Fails with
// the reason when neither gives a 4.3 core context with compute shaders. GL debug messages go to
// the log (warnings and errors; everything with RELUME_GL_DEBUG=1).
Expected<std::unique_ptr<Context>> createHeadlessContext();

}  // namespace relume::gpu
