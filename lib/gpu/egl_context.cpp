// The headless EGL context (PLATFORM.md "Headless OpenGL"): with libepoxy, the display comes from
// eglGetPlatformDisplayEXT (eglGetPlatformDisplay aborts inside epoxy), the context has no config
// and no surface; work renders into framebuffers and storage buffers.
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "gpu/context.h"

namespace relume::gpu {
namespace {

// An initialised EGL display, terminated when its last context is gone. EGL hands out one
// handle per platform and device, and eglTerminate is not counted: every context on a handle
// shares one Display (displayFor), so that ending one context never pulls the display from
// under another. The registry's lock covers both the lookup and the terminate, so that a new
// context never initialises a display that an ending one is about to terminate.
struct Display {
    EGLDisplay handle = EGL_NO_DISPLAY;
};

std::mutex& displayMutex() {
    static std::mutex m;
    return m;
}

std::map<EGLDisplay, std::weak_ptr<Display>>& displays() {
    static std::map<EGLDisplay, std::weak_ptr<Display>> d;
    return d;
}

Expected<std::shared_ptr<Display>> displayFor(EGLDisplay handle, const std::string& platform) {
    std::lock_guard lock(displayMutex());
    if (auto alive = displays()[handle].lock()) return alive;
    EGLint major = 0, minor = 0;
    if (!eglInitialize(handle, &major, &minor)) return fail(platform + ": eglInitialize failed");
    std::shared_ptr<Display> display(new Display{handle}, [](Display* d) {
        std::lock_guard held(displayMutex());
        auto it = displays().find(d->handle);
        if (it != displays().end() && it->second.expired()) {
            displays().erase(it);
            eglTerminate(d->handle);
        }
        delete d;
    });
    displays()[handle] = display;
    return display;
}

const EGLint kAttributes[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 3,
                              EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};

class EglContext final : public Context {
public:
    EglContext(std::shared_ptr<Display> display, EGLContext context, std::string platform)
        : m_display(std::move(display)), m_context(context), m_platform(std::move(platform)) {
        // Made current once to read the driver's strings, then left as the caller had it.
        eglBindAPI(EGL_OPENGL_API);
        const EGLContext previous = eglGetCurrentContext();
        eglMakeCurrent(m_display->handle, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context);
        readInfo(m_platform);
        routeDebugOutput();
        if (previous != EGL_NO_CONTEXT && previous != m_context)
            eglMakeCurrent(m_display->handle, EGL_NO_SURFACE, EGL_NO_SURFACE, previous);
    }
    ~EglContext() override {
        eglBindAPI(EGL_OPENGL_API);
        if (eglGetCurrentContext() == m_context)
            eglMakeCurrent(m_display->handle, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(m_display->handle, m_context);
    }
    Status makeCurrent() override {
        eglBindAPI(EGL_OPENGL_API);  // per thread: a new thread starts with OpenGL ES bound
        if (!eglMakeCurrent(m_display->handle, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context))
            return fail(ErrorCode::GpuUnavailable,
                        "the GL context cannot be made current (EGL error " + std::to_string(eglGetError()) +
                            "; is it current on another thread?)");
        return {};
    }
    void doneCurrent() override {
        eglBindAPI(EGL_OPENGL_API);
        if (eglGetCurrentContext() == m_context)
            eglMakeCurrent(m_display->handle, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    Expected<std::unique_ptr<Context>> createShared() const override {
        EGLContext shared = eglCreateContext(m_display->handle, EGL_NO_CONFIG_KHR, m_context, kAttributes);
        if (shared == EGL_NO_CONTEXT)
            return fail(ErrorCode::GpuUnavailable,
                        m_platform + ": the driver gives no second context in the share group (EGL error " +
                            std::to_string(eglGetError()) + ")");
        // Created here, it was made current here to read its info: released again below.
        auto c = std::unique_ptr<Context>(new EglContext(m_display, shared, m_platform));
        if (eglGetCurrentContext() == shared) c->doneCurrent();
        return c;
    }

private:
    std::shared_ptr<Display> m_display;
    EGLContext m_context;
    std::string m_platform;
};

// A 4.3 core context on the display, or the reason there is none.
Expected<std::unique_ptr<Context>> contextOn(EGLDisplay handle, const std::string& platform) {
    if (handle == EGL_NO_DISPLAY) return fail(platform + ": no display");
    auto display = displayFor(handle, platform);
    if (!display) return std::unexpected(display.error());
    if (!eglBindAPI(EGL_OPENGL_API)) return fail(platform + ": no desktop OpenGL");
    EGLContext context = eglCreateContext(handle, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, kAttributes);
    if (context == EGL_NO_CONTEXT) return fail(platform + ": the driver gives no OpenGL 4.3 core context");
    return std::unique_ptr<Context>(new EglContext(std::move(*display), context, platform));
}

}  // namespace

Expected<std::unique_ptr<Context>> createHeadlessContext() {
    std::string reasons;
    if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
        auto c = contextOn(eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr),
                           "egl-surfaceless");
        if (c) return c;
        reasons += c.error().message;
    }
    if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration")) {
        EGLint count = 0;
        eglQueryDevicesEXT(0, nullptr, &count);
        std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(std::max(count, 0)));
        if (count > 0) eglQueryDevicesEXT(count, devices.data(), &count);
        for (EGLDeviceEXT device : devices) {
            auto c = contextOn(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, device, nullptr), "egl-device");
            if (c) return c;
            reasons += (reasons.empty() ? "" : "; ") + c.error().message;
        }
    }
    return fail("no OpenGL 4.3 context" + (reasons.empty() ? std::string(" (no EGL platform to try)") : " (" + reasons + ")"));
}

}  // namespace relume::gpu
