# Alignment: PnP rough start, mutual-information refinement.
# Other alignment tests join this target with target_sources(test_align PRIVATE ...).
add_executable(test_align unit/test_pnp.cpp unit/test_point_pairs.cpp)
target_link_libraries(test_align PRIVATE relume_test_support GTest::gtest_main relume_warnings)
gtest_discover_tests(test_align PROPERTIES LABELS unit)
target_sources(test_align PRIVATE unit/test_mi_align.cpp)
target_sources(test_align PRIVATE unit/test_photo_alignment.cpp)
