# The studio's GL context (label gl): a QGuiApplication needs a display, so the binary runs under
# Xvfb (Qt 6.4's offscreen platform gives no usable 4.3 context) as one ctest entry.
add_executable(test_studio studio/test_qt_context.cpp gl/synthetic_samples.cpp gl/gl_error_probe.cpp)
target_link_libraries(test_studio PRIVATE relume_studio_gl relume_test_support relume::fit PkgConfig::EPOXY GTest::gtest relume_warnings)
find_program(RELUME_XVFB_RUN xvfb-run REQUIRED)  # Debian package xvfb (scripts/setup.sh)
add_test(NAME studio_qt_context COMMAND ${RELUME_XVFB_RUN} -a -s "-screen 0 640x480x24" $<TARGET_FILE:test_studio>)
set_tests_properties(studio_qt_context PROPERTIES LABELS gl TIMEOUT 300)
