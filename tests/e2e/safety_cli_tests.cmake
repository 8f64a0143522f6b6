# Outputs, names, light values and concurrent commands that must never harm a project (sources
# added to test_cli).
target_sources(test_cli PRIVATE ${CMAKE_CURRENT_LIST_DIR}/test_cli_safety.cpp)
