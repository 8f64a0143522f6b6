#pragma once
// The studio's process-wide setup, shared by relume-studio, its tests and its benchmark.
namespace relume::studio {

// Before the QApplication: contexts shared between widgets, OpenGL 4.3 core by default.
void prepareApplication();
// After it: the studio's Qt resources (its viewport shaders, studio.qrc), which live in a static
// library and must be registered once before the first viewport is made.
void initResources();

}  // namespace relume::studio
