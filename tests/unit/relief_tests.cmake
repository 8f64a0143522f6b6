add_executable(test_relief unit/test_relief.cpp)
target_link_libraries(test_relief PRIVATE relume::relief GTest::gtest_main relume_warnings)
gtest_discover_tests(test_relief PROPERTIES LABELS unit)
