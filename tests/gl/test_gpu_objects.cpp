// The gpu module: RAII objects without and with a context, the headless context's limits, shader
// compile errors with the driver's log, and dispatches beyond the per-axis group limit.
#include <gtest/gtest.h>

#include "gl/gl_error_probe.h"
#include "gl/gl_test_context.h"
#include "gpu/gl_objects.h"
#include "gpu/shaders.h"

namespace relume {
namespace {

TEST(GpuObjects, EmptyStateOwnsNothingAndMoves) {
    gpu::Buffer a(gpu::NoCreate);
    EXPECT_TRUE(a.empty());
    gpu::Buffer b = std::move(a);
    EXPECT_TRUE(b.empty());
    gpu::ComputeProgram p(gpu::NoCreate);
    EXPECT_TRUE(p.empty());
    gpu::ComputeProgram q = std::move(p);
    EXPECT_TRUE(q.empty());
}

TEST(GpuObjects, DispatchSizeNeverExceedsTheAxisLimit) {
    for (std::size_t items : {std::size_t{0}, std::size_t{1}, std::size_t{64}, std::size_t{65}, std::size_t{4194240},
                              std::size_t{4194304} + 1, std::size_t{17000001}, std::size_t{1} << 31}) {
        const auto d = gpu::dispatchSize(items, 64);
        EXPECT_LE(d.x, 65535u) << items;
        EXPECT_LE(d.y, 65535u) << items;
        EXPECT_GE(std::size_t{d.x} * d.y * 64, items) << items;
        if (items) {
            EXPECT_LT((std::size_t{d.x} * d.y - d.x) * 64, items) << "one row too many for " << items;
        }
    }
}

TEST(GpuContext, HeadlessContextHasComputeShaders) {
    RELUME_REQUIRE_GL(ctx);
    const auto& info = ctx.info();
    EXPECT_FALSE(info.renderer.empty());
    EXPECT_GE(info.maxWorkGroupCount[0], 65535);
    EXPECT_GE(info.maxWorkGroupInvocations, 1024);
    EXPECT_GE(info.maxStorageBlockBytes, std::int64_t{128} << 20);
    EXPECT_NE(info.describe().find(info.renderer), std::string::npos);
}

TEST(GpuContext, GlErrorsReachTheLog) {
    RELUME_REQUIRE_GL(ctx);
    const auto lines = test::warningsOfAGlError();
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_EQ(lines[0].rfind("GL: ", 0), 0u) << lines[0];
}

TEST(GpuShaders, CompileErrorsCarryTheDriverLog) {
    RELUME_REQUIRE_GL(ctx);
    auto broken = gpu::ComputeProgram::create("broken.comp", "layout(local_size_x = 1) in;\nvoid main() { undefinedName = 1; }\n");
    ASSERT_FALSE(broken);
    EXPECT_NE(broken.error().message.find("shader broken.comp does not compile"), std::string::npos) << broken.error().message;
    EXPECT_NE(broken.error().message.find("undefinedName"), std::string::npos) << broken.error().message;
    auto missing = gpu::loadComputeProgram("no_such.comp");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("no shader named no_such.comp"), std::string::npos);
    auto embedded = gpu::loadComputeProgram("fit_moments.comp");
    EXPECT_TRUE(embedded) << embedded.error().message;
}

// 17 M items: a 1-D dispatch would need 265,626 groups of 64, four times the axis limit.
TEST(GpuDispatch, MoreThanSixteenMillionItemsAreAllReached) {
    RELUME_REQUIRE_GL(ctx);
    auto common = gpu::shaderSource("common.glsl");
    ASSERT_TRUE(common) << common.error().message;
    const std::string source = "layout(local_size_x = 64) in;\n" + *common + R"(
layout(std430, binding = 0) writeonly buffer Out { uint values[]; };
uniform uint uCount;
void main() {
    const uint i = dispatchIndex();
    if (i >= uCount) return;
    values[i] = i * 3u + 1u;
}
)";
    auto program = gpu::ComputeProgram::create("index_test.comp", source);
    ASSERT_TRUE(program) << program.error().message;
    constexpr std::size_t kItems = 17000001;
    auto buffer = gpu::Buffer::create(kItems * sizeof(std::uint32_t));
    ASSERT_TRUE(buffer) << buffer.error().message;
    buffer->bindStorage(0);
    program->set("uCount", static_cast<std::uint32_t>(kItems));
    program->dispatch(kItems);
    std::vector<std::uint32_t> values(kItems);
    ASSERT_TRUE(buffer->download(0, kItems * sizeof(std::uint32_t), values.data()));
    std::size_t wrong = 0;
    for (std::size_t i = 0; i < kItems; ++i) wrong += values[i] != static_cast<std::uint32_t>(i * 3 + 1);
    EXPECT_EQ(wrong, 0u);
}

TEST(GpuObjects, OversizedBufferIsAClearError) {
    RELUME_REQUIRE_GL(ctx);
    const auto limit = static_cast<std::size_t>(ctx.info().maxStorageBlockBytes);
    auto huge = gpu::Buffer::create(limit + 1);
    ASSERT_FALSE(huge);
    EXPECT_NE(huge.error().message.find("storage block limit"), std::string::npos) << huge.error().message;
}

}  // namespace
}  // namespace relume
