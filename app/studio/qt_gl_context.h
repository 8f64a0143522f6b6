#pragma once
// The studio's GL context: a gpu::Context on a QOpenGLContext, so that every GPU stage of the
// pipeline (projection, moments, fit, renderer, suggestion) runs inside the Qt application,
// sharing its objects with the viewer's QOpenGLWidget (the fit's resident coefficients are drawn
// without a round trip through the CPU). It draws into no window: an offscreen surface is enough
// to make it current, and the work renders into framebuffers and storage buffers.
//
// Qt rules: create it on the GUI thread after the QGuiApplication and use it there (makeCurrent
// fails on another thread instead of Qt aborting); release every GL object made on it before the
// context.
#include <memory>

#include "base/error.h"
#include "gpu/context.h"

class QOpenGLContext;

namespace relume::studio {

// A 4.3 core context with debug output routed to the log, sharing objects with `shareWith` when
// given (the viewer's context). Fails with the reason when the platform gives no 4.3 context.
Expected<std::unique_ptr<gpu::Context>> createQtContext(QOpenGLContext* shareWith = nullptr);

}  // namespace relume::studio
