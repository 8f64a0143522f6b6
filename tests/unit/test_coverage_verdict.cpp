// The "enough / not yet" rule of a view's coverage (docs/method.md "Coverage").
#include <gtest/gtest.h>

#include "pipeline/session.h"

namespace relume {
namespace {

pipeline::ViewCoverage counts(std::size_t visible, std::size_t fitted, double p90) {
    pipeline::ViewCoverage c;
    c.visible = visible;
    c.fitted = fitted;
    c.p90GapDeg = p90;
    pipeline::judgeCoverage(c);
    return c;
}

TEST(CoverageVerdict, NeedsBothFittedVerticesAndSmallGaps) {
    EXPECT_TRUE(counts(1000, 960, 18.0).enough);
    EXPECT_EQ(counts(1000, 960, 18.0).verdict.rfind("enough: 96 %", 0), 0u) << counts(1000, 960, 18.0).verdict;
    EXPECT_FALSE(counts(1000, 940, 18.0).enough);  // 94 % fitted
    EXPECT_FALSE(counts(1000, 990, 21.0).enough);  // gaps too large
    EXPECT_NE(counts(1000, 990, 21.0).verdict.find("21° or less (20° needed)"), std::string::npos) << counts(1000, 990, 21.0).verdict;
    EXPECT_FALSE(counts(0, 0, 0.0).enough);
    EXPECT_NE(counts(0, 0, 0.0).verdict.find("no vertex"), std::string::npos);
}

}  // namespace
}  // namespace relume
