# relume photo/view/history/undo/redo/purge end to end (sources added to test_cli).
target_sources(test_cli PRIVATE ${CMAKE_CURRENT_LIST_DIR}/test_cli_history.cpp)
