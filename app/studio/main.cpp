// relume-studio: the desktop application (main_window.h), or one frame of its viewport for a
// script (--screenshot, screenshot.h). Options: relume-studio --help.
#include <QApplication>
#include <QDir>
#include <QIcon>
#include <QTimer>

#include "base/version.h"
#include "display_guard.h"
#include "main_window.h"
#include "screenshot.h"
#include "studio_options.h"
#include "studio_resources.h"

namespace {
void describeApplication() {
    QCoreApplication::setOrganizationName("Relume");
    QCoreApplication::setApplicationName("Relume Studio");
    QCoreApplication::setApplicationVersion(QString::fromStdString(relume::version::describe()));
}
}  // namespace

int main(int argc, char** argv) {
    using namespace relume::studio;
    if (asksOnlyForText(argc, argv)) {  // --help and --version work without a display
        QCoreApplication text(argc, argv);
        describeApplication();
        parseStudioOptions(text);  // prints and exits
        return 0;
    }
    prepareApplication();
    guardDisplay();
    QApplication app(argc, argv);
    releaseDisplayGuard();
    describeApplication();
    // The window's name and icon: Wayland takes them from the desktop entry, X11 from the window
    // icon, here the installed hicolor icon (none in a build tree, where Qt draws its default).
    QGuiApplication::setDesktopFileName("org.relume.Relume");
    QApplication::setWindowIcon(QIcon::fromTheme("org.relume.Relume"));
    initResources();
    const auto options = parseStudioOptions(app);

    if (!options.screenshot.isEmpty()) {
        ScreenshotRun run(options);
        QTimer::singleShot(0, &run, &ScreenshotRun::start);
        return QApplication::exec();
    }
    MainWindow window;
    if (options.cpu) window.viewport()->setCpuOnly(true);  // else the saved choice (View menu)
    window.show();
    if (!options.project.isEmpty()) window.openProject(QDir(options.project).absolutePath(), options);
    return QApplication::exec();
}
