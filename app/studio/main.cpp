// relume-studio: the desktop application (main_window.h), or one frame of its viewport for a
// script (--screenshot, screenshot.h). Options: relume-studio --help.
#include <QApplication>
#include <QDir>
#include <QTimer>

#include "main_window.h"
#include "screenshot.h"
#include "studio_options.h"
#include "studio_resources.h"

int main(int argc, char** argv) {
    relume::studio::prepareApplication();
    QApplication app(argc, argv);
    QApplication::setOrganizationName("Relume");
    QApplication::setApplicationName("Relume Studio");
    QApplication::setApplicationVersion(RELUME_VERSION);
    relume::studio::initResources();
    const auto options = relume::studio::parseStudioOptions(app);

    if (!options.screenshot.isEmpty()) {
        relume::studio::ScreenshotRun run(options);
        QTimer::singleShot(0, &run, &relume::studio::ScreenshotRun::start);
        return QApplication::exec();
    }
    relume::studio::MainWindow window;
    if (options.cpu) window.viewport()->setCpuOnly(true);  // else the saved choice (View menu)
    window.show();
    if (!options.project.isEmpty()) window.openProject(QDir(options.project).absolutePath(), options);
    return QApplication::exec();
}
