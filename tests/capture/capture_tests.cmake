# The tethered capture (lib/capture): a camera that injects faults, the watch folder, RAW, kill -9,
# and the real libgphoto2 path on its virtual camera.
add_library(relume_capture_test_support STATIC support/fault_camera.cpp capture/capture_fixture.cpp capture/capture_driver.cpp)
find_package(TIFF REQUIRED)  # writes the synthetic linear DNG of a RAW+JPEG pair
target_link_libraries(relume_capture_test_support PUBLIC relume::capture relume_test_support GTest::gtest
                      PRIVATE opencv_imgcodecs TIFF::TIFF relume_warnings)

add_executable(capture_crash_helper capture/capture_crash_helper.cpp)
target_link_libraries(capture_crash_helper PRIVATE relume_capture_test_support relume_warnings)

add_executable(test_capture capture/test_capture_faults.cpp capture/test_capture_sources.cpp capture/test_capture_crash.cpp)
target_link_libraries(test_capture PRIVATE relume_capture_test_support GTest::gtest_main relume_warnings)
target_compile_definitions(test_capture PRIVATE RELUME_TEST_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
                           CAPTURE_CRASH_HELPER="$<TARGET_FILE:capture_crash_helper>")
add_dependencies(test_capture capture_crash_helper)
gtest_discover_tests(test_capture DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT 300)

# The virtual camera: libgphoto2 2.5.31 with its virtual USB port, built once into a cache outside
# the tree (scripts/build-virtual-camera) and put in front of Debian's 2.5.30 for these tests only.
if(DEFINED ENV{XDG_CACHE_HOME})
  set(_relume_cache "$ENV{XDG_CACHE_HOME}")
else()
  set(_relume_cache "$ENV{HOME}/.cache")
endif()
set(RELUME_VCAMERA_PREFIX "${_relume_cache}/relume/vcamera-2.5.31" CACHE PATH "where the virtual camera's libgphoto2 is built")
add_test(NAME virtual_camera_build COMMAND ${PROJECT_SOURCE_DIR}/scripts/build-virtual-camera ${RELUME_VCAMERA_PREFIX})
set_tests_properties(virtual_camera_build PROPERTIES FIXTURES_SETUP vcamera LABELS capture TIMEOUT 900)

add_executable(test_capture_vcamera capture/test_capture_vcamera.cpp)
target_link_libraries(test_capture_vcamera PRIVATE relume_capture_test_support relume::capture GTest::gtest_main relume_warnings)
target_compile_definitions(test_capture_vcamera PRIVATE RELUME_CLI="$<TARGET_FILE:relume>")
add_dependencies(test_capture_vcamera relume)
set(RELUME_VCAMERA_ENV
  "LD_LIBRARY_PATH=${RELUME_VCAMERA_PREFIX}/lib"
  "IOLIBS=${RELUME_VCAMERA_PREFIX}/lib/libgphoto2_port/0.12.2"
  "CAMLIBS=${RELUME_VCAMERA_PREFIX}/lib/libgphoto2/2.5.31")
gtest_discover_tests(test_capture_vcamera DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS capture TIMEOUT 300 FIXTURES_REQUIRED vcamera ENVIRONMENT "${RELUME_VCAMERA_ENV}")
