# The flows a user follows on site, in order, against known truth (sources added to test_cli).
target_sources(test_cli PRIVATE ${CMAKE_CURRENT_LIST_DIR}/test_cli_flows.cpp)
