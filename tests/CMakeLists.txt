find_package(GTest REQUIRED)
include(GoogleTest)

# Tests read real data from the shared folder beside the source tree (shared/data/README.md).
set(RELUME_TEST_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data")

add_library(relume_test_support STATIC support/test_support.cpp)
target_include_directories(relume_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relume_test_support PUBLIC relume::lab GTest::gtest PRIVATE relume_warnings)
# ... and the sample that ships in the source tree (data/), which every clone has.
target_compile_definitions(relume_test_support PUBLIC RELUME_TEST_DATA_DIR="${RELUME_TEST_DATA_DIR}"
                           RELUME_SAMPLE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_executable(test_unit
  unit/test_lp_file.cpp unit/test_light_frames.cpp unit/test_camera_json.cpp
  unit/test_project_file.cpp unit/test_mesh_io.cpp unit/test_image_io.cpp
  unit/test_raster.cpp unit/test_sample_store.cpp unit/test_fitter.cpp
  unit/test_projection.cpp unit/test_render.cpp unit/test_session.cpp
  unit/test_sphere_outline.cpp unit/test_sphere_lights.cpp unit/test_next_light.cpp
  unit/test_coverage_verdict.cpp unit/test_models.cpp unit/test_propagation.cpp unit/test_learned_basis.cpp
  unit/test_session_history.cpp)
target_link_libraries(test_unit PRIVATE relume_test_support OpenMeshCore opencv_imgcodecs GTest::gtest_main relume_warnings)
gtest_discover_tests(test_unit PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

# The Session's threading contract under load; its own executable, so that the ThreadSanitizer
# preset (scripts/run-tsan) builds and runs only this.
add_executable(test_threads unit/test_session_threads.cpp)
target_link_libraries(test_threads PRIVATE relume_test_support GTest::gtest_main relume_warnings)
gtest_discover_tests(test_threads PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)

include(unit/relief_tests.cmake)
include(unit/camera_format_tests.cmake)
include(unit/align_tests.cmake)

# Accuracy of the whole pipeline on synthetic scenes and real RTI data (the issue's figures held
# to thresholds); runs the library, not the CLI.
add_executable(test_accuracy e2e/test_accuracy.cpp e2e/test_light_accuracy.cpp e2e/test_guide_experiment.cpp)
target_link_libraries(test_accuracy PRIVATE relume_test_support GTest::gtest_main relume_warnings)
gtest_discover_tests(test_accuracy PROPERTIES LABELS e2e DISCOVERY_TIMEOUT 60)

# The CLI end to end: its exit codes, messages, --json documents and files.
add_executable(test_cli e2e/test_cli.cpp e2e/test_cli_install.cpp)
target_link_libraries(test_cli PRIVATE relume_test_support GTest::gtest_main relume_warnings TinyGLTF::TinyGLTF)
target_compile_definitions(test_cli PRIVATE RELUME_CLI="$<TARGET_FILE:relume>")
add_dependencies(test_cli relume)
# `relume demo` and `relume bench` find the sample data through $RELUME_DATA (never a path built in).
gtest_discover_tests(test_cli PROPERTIES LABELS e2e ENVIRONMENT "RELUME_DATA=${RELUME_TEST_DATA_DIR}" DISCOVERY_TIMEOUT 60)

add_test(NAME architecture COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/architecture_check.sh)
set_tests_properties(architecture PROPERTIES LABELS unit)

# The desktop entry and AppStream metadata as the packages carry them, and a man page per command
# (scripts/package checks the packages themselves: lintian, validate-tree, install and purge).
add_test(NAME packaging_metadata COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging_check.sh ${PROJECT_SOURCE_DIR}
         ${CMAKE_BINARY_DIR} $<TARGET_FILE:relume>)
set_tests_properties(packaging_metadata PROPERTIES LABELS unit)

# Camera import/export through the CLI (adds its sources to test_cli).
include(e2e/camera_cli_tests.cmake)
include(e2e/align_cli_tests.cmake)
include(unit/color_tests.cmake)
include(e2e/color_cli_tests.cmake)
include(gl/gpu_tests.cmake)
include(capture/capture_tests.cmake)
if(RELUME_BUILD_STUDIO)
  include(studio/studio_tests.cmake)
endif()
include(e2e/device_cli_tests.cmake)
include(e2e/suggest_cli_tests.cmake)
include(e2e/models_cli_tests.cmake)
include(e2e/flows_cli_tests.cmake)
include(e2e/safety_cli_tests.cmake)
include(e2e/check_cli_tests.cmake)
include(e2e/history_cli_tests.cmake)
