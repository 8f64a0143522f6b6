#pragma once
// The viewport widget's own GL context seen as a gpu::Context, so that the GPU renderer
// (render/gpu_relight_renderer.h) draws into storage buffers the widget then shows. Made current
// through the widget (its framebuffer bound); GUI thread only; it shares with nothing it makes.
#include <QOpenGLWidget>

#include "gpu/context.h"

namespace relume::studio {

class WidgetGlContext final : public gpu::Context {
public:
    // The widget's context must be current (initializeGL).
    explicit WidgetGlContext(QOpenGLWidget& widget) : m_widget(&widget) { readInfo("qt-widget"); }
    Status makeCurrent() override {
        m_widget->makeCurrent();
        return {};
    }
    void doneCurrent() override { m_widget->doneCurrent(); }
    Expected<std::unique_ptr<gpu::Context>> createShared() const override {
        return fail("internal: the viewport's context makes no shared contexts");
    }

private:
    QOpenGLWidget* m_widget;
};

}  // namespace relume::studio
