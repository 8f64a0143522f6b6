// The light-from-sphere figures, held to the thresholds.
#include <gtest/gtest.h>

#include <iostream>

#include "lab/light_experiments.h"
#include "support/test_support.h"

using namespace relume;

// The figures: synthetic mean ≤ 0.25°, max ≤ 1°; real median ≤ 2° against lights.txt.
TEST(LightAccuracy, SyntheticSpheresAnywhereInTheFrame) {
    lab::SphereLightSpec spec;  // 60 lights, elevations 10–90°, 5 placements, 8-bit with noise
    auto r = lab::runSyntheticSphereLights(spec);
    ASSERT_TRUE(r) << r.error().message;
    std::cout << "synthetic: " << r->errorsDeg.size() << " lights, mean " << r->meanDeg << "°, max " << r->maxDeg
              << "°, outline error " << r->outlineErrorPx << " px, failed " << r->failed << "\n";
    EXPECT_EQ(r->failed, 0u);
    EXPECT_EQ(r->errorsDeg.size(), 300u);
    EXPECT_LE(r->meanDeg, 0.25);
    EXPECT_LE(r->maxDeg, 1.0);
    EXPECT_LE(r->outlineErrorPx, 0.25);
}

TEST(LightAccuracy, RealChromeSphereAgreesWithItsReference) {
    for (const bool detected : {false, true}) {
        auto r = lab::runUwChromeLights(test::dataPath("uw_psm"), detected);
        ASSERT_TRUE(r) << r.error().message;
        std::cout << (detected ? "detected outline" : "outline from the mask") << ":";
        for (std::size_t i = 0; i < r->errorsDeg.size(); ++i) std::cout << " " << r->names[i] << " " << r->errorsDeg[i] << "°";
        std::cout << "\nuw_psm chrome: median " << r->medianDeg << "°, mean " << r->meanDeg << "°, detected outline vs mask "
                  << r->outlineErrorPx << " px\n";
        EXPECT_EQ(r->failed, 0u);
        // With the detected outline (the product's path) the median must reach 2°; the circle of
        // the set's mask (a hand-given outline) lands a little further, at about 2.4°.
        EXPECT_LE(r->medianDeg, detected ? 2.0 : 2.6);
        EXPECT_GE(r->outlineErrorPx, 0.0) << "the outline must be found automatically";
        EXPECT_LE(r->outlineErrorPx, 2.0);
    }
}
