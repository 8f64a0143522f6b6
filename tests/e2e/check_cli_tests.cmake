# `relume check` on whole and spoiled projects, and kill -9 at random instants of the commands
# that change a project (sources added to test_cli).
target_sources(test_cli PRIVATE ${CMAKE_CURRENT_LIST_DIR}/test_cli_check.cpp ${CMAKE_CURRENT_LIST_DIR}/test_crash_anywhere.cpp)
