# The studio's parts that exist so far: its GL context (a gpu::Context on Qt). The application
# itself (Qt Widgets + QOpenGLWidget, still to come) builds on them.
find_package(Qt6 6.4 REQUIRED COMPONENTS Gui)

add_library(relume_studio_gl STATIC qt_gl_context.cpp)
target_include_directories(relume_studio_gl PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relume_studio_gl PUBLIC relume::gpu Qt6::Gui PRIVATE relume_warnings)
