#include "qt_gl_context.h"

#include <QGuiApplication>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QSurfaceFormat>
#include <QThread>

#include <string>
#include <utility>

namespace relume::studio {
namespace {

QSurfaceFormat computeFormat() {
    QSurfaceFormat f;
    f.setRenderableType(QSurfaceFormat::OpenGL);
    f.setVersion(4, 3);
    f.setProfile(QSurfaceFormat::CoreProfile);
    f.setOption(QSurfaceFormat::DebugContext);
    return f;
}

class QtContext final : public gpu::Context {
public:
    QtContext(std::unique_ptr<QOpenGLContext> context, std::unique_ptr<QOffscreenSurface> surface)
        : m_surface(std::move(surface)), m_context(std::move(context)) {
        m_context->makeCurrent(m_surface.get());
        readInfo("qt");
        routeDebugOutput();
    }
    Status makeCurrent() override {
        // Qt aborts the program when a context is made current away from its thread.
        if (m_context->thread() != QThread::currentThread())
            return fail("internal: the Qt GL context is used away from the GUI thread it belongs to");
        if (!m_context->makeCurrent(m_surface.get())) return fail("the Qt GL context cannot be made current");
        return {};
    }
    void doneCurrent() override {
        if (m_context->thread() == QThread::currentThread()) m_context->doneCurrent();
    }
    // Qt creates contexts on the GUI thread only: called there, the new one shares this one's objects.
    Expected<std::unique_ptr<gpu::Context>> createShared() const override { return createQtContext(m_context.get()); }

private:
    // The context goes first (it releases itself from the surface), then the surface. GL objects
    // made on it must be gone before either.
    std::unique_ptr<QOffscreenSurface> m_surface;
    std::unique_ptr<QOpenGLContext> m_context;
};

}  // namespace

Expected<std::unique_ptr<gpu::Context>> createQtContext(QOpenGLContext* shareWith) {
    if (!QGuiApplication::instance()) return fail("internal: the Qt GL context needs a QGuiApplication first");
    // QOffscreenSurface::create must run on the GUI thread.
    if (QThread::currentThread() != QGuiApplication::instance()->thread())
        return fail("internal: the Qt GL context is created on the GUI thread");
    const QSurfaceFormat format = computeFormat();
    auto context = std::make_unique<QOpenGLContext>();
    context->setFormat(format);
    if (shareWith) context->setShareContext(shareWith);
    if (!context->create())
        return fail("Qt gives no OpenGL context on the \"" + QGuiApplication::platformName().toStdString() +
                    "\" platform; run the studio on an X or Wayland display (headless: under Xvfb)");
    const QSurfaceFormat got = context->format();
    if (got.profile() != QSurfaceFormat::CoreProfile || std::make_pair(got.majorVersion(), got.minorVersion()) < std::make_pair(4, 3))
        return fail("the driver gives OpenGL " + std::to_string(got.majorVersion()) + "." +
                    std::to_string(got.minorVersion()) + ", not the 4.3 core profile that compute shaders need");
    auto surface = std::make_unique<QOffscreenSurface>();
    surface->setFormat(got);
    surface->create();
    if (!surface->isValid()) return fail("Qt cannot create an offscreen surface for the GL context");
    if (!context->makeCurrent(surface.get())) return fail("the Qt GL context cannot be made current");
    return std::unique_ptr<gpu::Context>(new QtContext(std::move(context), std::move(surface)));
}

}  // namespace relume::studio
