# --device end to end (sources added to test_cli; needs a GL context, llvmpipe in CI).
target_sources(test_cli PRIVATE ${CMAKE_CURRENT_LIST_DIR}/test_cli_device.cpp)
