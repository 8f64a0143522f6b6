# The studio under a real X server (Xvfb with Mesa; PLATFORM.md): Qt 6.4's offscreen platform
# gives no usable 4.3 context, so every studio binary runs through xvfb-run (label gl).
find_program(RELUME_XVFB_RUN xvfb-run REQUIRED)  # Debian package xvfb (scripts/setup.sh)
set(RELUME_XVFB ${RELUME_XVFB_RUN} -a -s "-screen 0 1600x1000x24")

# The studio's GL context (app/studio/qt_gl_context.h): one ctest entry.
add_executable(test_studio studio/test_qt_context.cpp gl/synthetic_samples.cpp gl/gl_error_probe.cpp)
target_link_libraries(test_studio PRIVATE relume_studio_gl relume_test_support relume::fit PkgConfig::EPOXY GTest::gtest relume_warnings)
add_test(NAME studio_qt_context COMMAND ${RELUME_XVFB} $<TARGET_FILE:test_studio>)
set_tests_properties(studio_qt_context PROPERTIES LABELS gl TIMEOUT 300)

# The application driven as a user drives it (QTest), its viewport against `relume render`, kill -9,
# cancel, responsiveness. Screenshots are kept in the build tree's test-artefacts/studio.
find_package(Qt6 6.4 REQUIRED COMPONENTS Test)
add_executable(test_studio_app studio/test_studio_app.cpp studio/test_studio_units.cpp studio/studio_test_support.cpp
  studio/test_studio_capture.cpp)
target_link_libraries(test_studio_app PRIVATE relume_studio_app relume_test_support relume_capture_test_support Qt6::Test GTest::gtest relume_warnings)
target_compile_definitions(test_studio_app PRIVATE
  RELUME_CLI="$<TARGET_FILE:relume>" RELUME_STUDIO="$<TARGET_FILE:relume-studio>"
  RELUME_STUDIO_ARTEFACTS="${CMAKE_BINARY_DIR}/test-artefacts/studio")
add_dependencies(test_studio_app relume relume-studio)
# Discovery and every test run through xvfb-run: a QApplication needs the display.
set_target_properties(test_studio_app PROPERTIES CROSSCOMPILING_EMULATOR "${RELUME_XVFB}")
set(RELUME_STUDIO_TEST_ENV "RELUME_DATA=${RELUME_TEST_DATA_DIR};XDG_RUNTIME_DIR=${CMAKE_BINARY_DIR}/xdg-runtime")
gtest_discover_tests(test_studio_app TEST_FILTER "*-StudioApp.TheEventLoop*" PROPERTIES LABELS gl TIMEOUT 600
  ENVIRONMENT "${RELUME_STUDIO_TEST_ENV}" DISCOVERY_TIMEOUT 120)
# The responsiveness test alone: another test on the two cores would measure the machine, not the studio.
gtest_discover_tests(test_studio_app TEST_FILTER "StudioApp.TheEventLoop*" PROPERTIES LABELS gl TIMEOUT 600 RUN_SERIAL TRUE
  ENVIRONMENT "${RELUME_STUDIO_TEST_ENV}" DISCOVERY_TIMEOUT 120)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/xdg-runtime)
file(CHMOD ${CMAKE_BINARY_DIR}/xdg-runtime DIRECTORY_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE)
