#pragma once
// `relume-studio PROJECT --screenshot F.png`: the project opened read-only, the model fitted as
// `relume render` fits it, one frame of the viewport drawn at the view's own size from its camera
// with the given light and mode, written as a PNG; then the application exits (0, or 1 with the
// reason on stderr).
#include <QObject>

#include "engine.h"
#include "studio_options.h"
#include "viewport/viewport.h"

namespace relume::studio {

class ScreenshotRun : public QObject {
    Q_OBJECT
public:
    explicit ScreenshotRun(StudioOptions options, QObject* parent = nullptr);
    void start();

private:
    void onOpened(const QString& what, bool ok, const QString& message);
    void draw();
    void failWith(const QString& message);
    StudioOptions m_options;
    Engine m_engine;
    Viewport m_viewport;
    int m_view = 0;
    bool m_waiting = false;  // for the coverage gaps or the validation of the mode
};

}  // namespace relume::studio
