# Relume Studio: the Qt 6 desktop application (README.md here). relume_studio_app holds all of it
# but main(), so that the GUI tests drive the same windows; relume_studio_gl is the studio's GL
# context for GPU work on Qt.
find_package(Qt6 6.4 REQUIRED COMPONENTS Gui Widgets OpenGL OpenGLWidgets Concurrent)

add_library(relume_studio_gl STATIC qt_gl_context.cpp)
target_include_directories(relume_studio_gl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relume_studio_gl PUBLIC relume::gpu Qt6::Gui PRIVATE relume_warnings)

add_library(relume_studio_app STATIC
  engine.cpp undo_adapter.cpp main_window.cpp new_project_wizard.cpp help.cpp studio_options.cpp screenshot.cpp
  studio_resources.cpp studio.qrc engine_capture.cpp capture_controller.cpp screen_blanker.cpp main_window_capture.cpp
  viewport/viewport.cpp viewport/orbit_camera.cpp viewport/display_modes.cpp
  panels/photos_panel.cpp panels/photo_status.cpp panels/light_dial.cpp panels/calibration_panel.cpp
  panels/capture_panel.cpp panels/clipping.cpp)
set_target_properties(relume_studio_app PROPERTIES AUTOMOC ON AUTORCC ON)
target_include_directories(relume_studio_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relume_studio_app
  PUBLIC relume::pipeline relume::capture Qt6::Widgets Qt6::OpenGL Qt6::OpenGLWidgets Qt6::Concurrent
  PRIVATE relume_warnings)

add_executable(relume-studio main.cpp display_guard.cpp)
target_link_libraries(relume-studio PRIVATE relume_studio_app relume_warnings)
set_target_properties(relume-studio PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
install(TARGETS relume-studio RUNTIME DESTINATION bin COMPONENT studio)

# The studio's benchmark (docs/benchmarks.md "Studio"): not installed, not part of the product.
if(RELUME_BUILD_TESTS)
  find_package(benchmark REQUIRED)
  add_executable(relume-studio-bench bench/studio_bench.cpp)
  target_link_libraries(relume-studio-bench PRIVATE relume_studio_app relume::lab benchmark::benchmark relume_warnings)
endif()
