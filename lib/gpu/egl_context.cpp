// The headless EGL context (PLATFORM.md "Headless OpenGL"): with libepoxy, the display comes from
// eglGetPlatformDisplayEXT (eglGetPlatformDisplay aborts inside epoxy), the context has no config
// and no surface; work renders into framebuffers and storage buffers.
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <vector>

#include "gpu/context.h"

namespace relume::gpu {
namespace {

class EglContext final : public Context {
public:
    EglContext(EGLDisplay display, EGLContext context, std::string platform) : m_display(display), m_context(context) {
        eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context);
        readInfo(std::move(platform));
        routeDebugOutput();
    }
    ~EglContext() override {
        eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(m_display, m_context);
        eglTerminate(m_display);
    }
    Status makeCurrent() override {
        if (!eglMakeCurrent(m_display, EGL_NO_SURFACE, EGL_NO_SURFACE, m_context))
            return fail("the GL context cannot be made current (EGL error " + std::to_string(eglGetError()) + ")");
        return {};
    }

private:
    EGLDisplay m_display;
    EGLContext m_context;
};

// A 4.3 core context on the display, or the reason there is none.
Expected<std::unique_ptr<Context>> contextOn(EGLDisplay display, const std::string& platform) {
    if (display == EGL_NO_DISPLAY) return fail(platform + ": no display");
    EGLint major = 0, minor = 0;
    if (!eglInitialize(display, &major, &minor)) return fail(platform + ": eglInitialize failed");
    if (!eglBindAPI(EGL_OPENGL_API)) {
        eglTerminate(display);
        return fail(platform + ": no desktop OpenGL");
    }
    const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 3,
                                 EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
    if (context == EGL_NO_CONTEXT) {
        eglTerminate(display);
        return fail(platform + ": the driver gives no OpenGL 4.3 core context");
    }
    return std::unique_ptr<Context>(new EglContext(display, context, platform));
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
