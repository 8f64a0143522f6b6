find_package(benchmark REQUIRED)

add_executable(relume main.cpp cli_common.cpp data_folder.cpp cli_json.cpp cmd_project.cpp cmd_lights.cpp cmd_fit.cpp cmd_demo.cpp cmd_bench.cpp cmd_bench_align.cpp cmd_bench_guide.cpp cmd_bench_rti.cpp cmd_bench_scale.cpp cmd_bench_speed.cpp cmd_camera.cpp cmd_align.cpp cmd_color.cpp cmd_suggest.cpp cmd_history.cpp cmd_check.cpp cmd_capture.cpp cmd_bench_capture.cpp)
target_link_libraries(relume PRIVATE relume::lab relume::capture opencv_imgcodecs opencv_imgproc CLI11::CLI11 benchmark::benchmark relume_warnings)
# Built into bin/ of the build tree, beside share/relume/data, as installed (packaging/cpack.cmake).
set_target_properties(relume PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS relume RUNTIME DESTINATION bin COMPONENT cli)
