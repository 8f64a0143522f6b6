#pragma once
// One headless GL context for the whole test binary (made once, kept current on the main thread).
#include <string>

#include "gpu/context.h"

namespace relume::test {

struct GlTestContext {
    gpu::Context* context = nullptr;  // nullptr: none, for `reason`
    std::string reason;
    bool allowMissing = false;        // RELUME_ALLOW_NO_GL=1: skip instead of failing
};
GlTestContext glContext();

}  // namespace relume::test

// In a test body: `ctx` is the current context; without one the test fails (or skips).
#define RELUME_REQUIRE_GL(ctx)                                            \
    const ::relume::test::GlTestContext ctx##Test = ::relume::test::glContext(); \
    if (!ctx##Test.context) {                                             \
        if (ctx##Test.allowMissing) GTEST_SKIP() << ctx##Test.reason;     \
        FAIL() << ctx##Test.reason;                                       \
    }                                                                     \
    [[maybe_unused]] ::relume::gpu::Context& ctx = *ctx##Test.context
