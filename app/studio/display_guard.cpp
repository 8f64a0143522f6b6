#include "display_guard.h"

#include <QString>
#include <QtGlobal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <unistd.h>

namespace relume::studio {
namespace {

QtMessageHandler previousHandler = nullptr;

const char* envOr(const char* name, const char* fallback) {
    const char* v = std::getenv(name);
    return v && *v ? v : fallback;
}

void onStartupMessage(QtMsgType type, const QMessageLogContext& context, const QString& message) {
    if (type != QtFatalMsg) {
        if (previousHandler) previousHandler(type, context, message);
        return;
    }
    const bool noDisplay = !std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY") && !std::getenv("QT_QPA_PLATFORM");
    if (noDisplay)
        std::fprintf(stderr, "relume-studio: error: there is no display to open a window on (DISPLAY and "
                             "WAYLAND_DISPLAY are not set).\n");
    else
        std::fprintf(stderr, "relume-studio: error: the display cannot be opened (DISPLAY=%s, WAYLAND_DISPLAY=%s, "
                             "QT_QPA_PLATFORM=%s): %s\n",
                     envOr("DISPLAY", "unset"), envOr("WAYLAND_DISPLAY", "unset"), envOr("QT_QPA_PLATFORM", "unset"),
                     message.toLocal8Bit().constData());
    std::fprintf(stderr,
                 "Start Relume Studio from a desktop session (over ssh: ssh -X). Without a display, `relume render "
                 "PROJECT --view V --light X,Y,Z --out F.png` draws a relit view, and `xvfb-run relume-studio PROJECT "
                 "--screenshot F.png` the studio's viewport.\n");
    std::fflush(stderr);
    ::_exit(2);  // not abort(): this is the user's situation, not a crash
}

}  // namespace

bool asksOnlyForText(int argc, char** argv) {
    for (int i = 1; i < argc; ++i) {
        for (const char* flag : {"-h", "--help", "--help-all", "-v", "--version"})
            if (std::strcmp(argv[i], flag) == 0) return true;
        if (std::strcmp(argv[i], "--") == 0) break;
    }
    return false;
}

void guardDisplay() { previousHandler = qInstallMessageHandler(onStartupMessage); }

void releaseDisplayGuard() { qInstallMessageHandler(previousHandler); }

}  // namespace relume::studio
