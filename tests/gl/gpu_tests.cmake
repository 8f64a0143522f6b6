# GPU tests (label gl): a real OpenGL context, EGL surfaceless on Mesa llvmpipe in CI, and the
# GPU stages compared with their CPU twins. Without any GL context they fail, unless
# RELUME_ALLOW_NO_GL=1 says the caller accepts that (then they skip).
add_executable(test_gpu gl/test_gpu_objects.cpp gl/test_gpu_fit.cpp gl/test_gpu_moments.cpp gl/gl_test_context.cpp
  gl/synthetic_samples.cpp gl/test_gpu_projection.cpp gl/test_gpu_render.cpp gl/test_gpu_align.cpp gl/test_gpu_basis_fit.cpp
  gl/test_gpu_normal_equations.cpp gl/test_gpu_ingest.cpp gl/gl_error_probe.cpp gl/test_gpu_shared_view.cpp)
target_link_libraries(test_gpu PRIVATE relume_test_support relume::gpu relume::fit relume::synth relume::render relume::suggest relume::align relume::pipeline PkgConfig::EPOXY GTest::gtest_main relume_warnings)
gtest_discover_tests(test_gpu PROPERTIES LABELS gl DISCOVERY_TIMEOUT 60)
