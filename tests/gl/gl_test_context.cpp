#include "gl/gl_test_context.h"

#include <cstdlib>

namespace relume::test {

GlTestContext glContext() {
    static Expected<std::unique_ptr<gpu::Context>> context = gpu::createHeadlessContext();
    GlTestContext t;
    t.allowMissing = std::getenv("RELUME_ALLOW_NO_GL") != nullptr;
    if (!context) {
        t.reason = "no GL context: " + context.error().message + " (RELUME_ALLOW_NO_GL=1 skips GL tests)";
        return t;
    }
    if (auto st = (*context)->makeCurrent(); !st) {
        t.reason = st.error().message;
        return t;
    }
    t.context = context->get();
    return t;
}

}  // namespace relume::test
