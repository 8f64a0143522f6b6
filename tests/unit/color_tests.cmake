# Colour calibration: colorimetry, chart detection and measurement, the fitted correction, on
# synthetic chart photos with a known cast and on the real chart photos of the shared data.
add_executable(test_color unit/test_color_science.cpp unit/test_color_chart.cpp unit/test_color_real.cpp)
target_link_libraries(test_color PRIVATE relume_test_support GTest::gtest_main relume_warnings)
gtest_discover_tests(test_color PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
