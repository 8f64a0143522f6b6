#include <gtest/gtest.h>

#include "io/camera_json.h"
#include "support/test_support.h"
#include "synth/shapes.h"

using namespace relume;

TEST(CameraJson, RoundTripAndProjection) {
    test::TempDir dir;
    auto cam = synth::lookAtCamera({1, 2, 5}, {0, 0, 0}, {0, 1, 0}, 640, 480, 35);
    cam.dist = {0.01, -0.002, 0.0001, 0.0002, 0.0};
    ASSERT_TRUE(io::writeCameraFile(dir / "c.json", cam));
    auto back = io::readCameraFile(dir / "c.json");
    ASSERT_TRUE(back) << back.error().message;
    EXPECT_EQ(back->width, 640);
    EXPECT_LT((back->R - cam.R).norm(), 1e-12);
    EXPECT_EQ(back->dist[1], -0.002);
    // The target projects to the principal point (OpenCV convention, pixel centres).
    auto p = back->project({0, 0, 0});
    ASSERT_TRUE(p);
    EXPECT_NEAR(p->x(), back->cx, 1e-9);
    EXPECT_NEAR(p->y(), back->cy, 1e-9);
}

TEST(CameraJson, ClearErrors) {
    test::TempDir dir;
    auto expectError = [&](const std::string& text, const std::string& needle) {
        test::writeText(dir / "c.json", text);
        auto c = io::readCameraFile(dir / "c.json");
        ASSERT_FALSE(c) << text;
        EXPECT_NE(c.error().message.find(needle), std::string::npos) << c.error().message;
        EXPECT_NE(c.error().message.find("c.json"), std::string::npos);
    };
    expectError("{", "not valid JSON");
    expectError(R"({"width":10,"height":10,"fx":5,"fy":5,"cx":5,"cy":5,"R":[[1,0,0],[0,1,0],[0,0,1]]})", "\"t\"");
    expectError(R"({"width":10,"height":10,"fx":5,"fy":5,"cx":5,"cy":5,"R":[[2,0,0],[0,1,0],[0,0,1]],"t":[0,0,0]})",
                "not a rotation");
    expectError(R"({"width":-3,"height":10,"fx":5,"fy":5,"cx":5,"cy":5,"R":[[1,0,0],[0,1,0],[0,0,1]],"t":[0,0,0]})",
                "positive integers");
    auto missing = io::readCameraFile(dir / "absent.json");
    ASSERT_FALSE(missing);
    EXPECT_NE(missing.error().message.find("file not found"), std::string::npos);
}
