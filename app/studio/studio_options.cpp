#include "studio_options.h"

#include <QCommandLineParser>
#include <QCoreApplication>
#include <cstdio>
#include <cstdlib>

namespace relume::studio {
namespace {

[[noreturn]] void usageError(const QString& message) {
    std::fprintf(stderr, "relume-studio: %s\nSee relume-studio --help.\n", message.toLocal8Bit().constData());
    std::exit(2);
}

}  // namespace

StudioOptions parseStudioOptions(const QCoreApplication& app) {
    QCommandLineParser parser;
    parser.setApplicationDescription(
        "Relume Studio: capture, fit and check a relightable appearance model of an object.\n"
        "Opens PROJECT when given. With --screenshot, draws one frame of the viewport (the view's camera,\n"
        "the light in that camera's frame, as `relume render`) into a PNG and exits, for scripts:\n"
        "  relume-studio relume-demo/project --view 0 --light 0.3,0.4,0.87 --mode relit --screenshot f.png");
    parser.addHelpOption();
    parser.addVersionOption();
    parser.addPositionalArgument("project", "a Relume project folder to open");
    const QCommandLineOption view("view", "the view (name or index) the viewport starts from; default: the first", "V");
    const QCommandLineOption light("light", "render light X,Y,Z in the view's camera frame (x right, y up, z to the camera); "
                                            "default 0,0,1", "X,Y,Z");
    const QCommandLineOption mode("mode", QString("display mode: %1; default relit").arg(QString::fromStdString(modeNameList())), "M");
    const QCommandLineOption screenshot("screenshot", "draw one frame into this PNG and exit", "F.png");
    const QCommandLineOption add("add", "add this photo to the view when the project is open (repeatable; each one a "
                                        "command of its own, as photos arriving from a camera)", "PHOTO");
    const QCommandLineOption lp("lp", "with --add: the photos' lights from this .lp file (else from the view's chrome spheres)", "FILE");
    const QCommandLineOption cpu("cpu-render", "draw the viewport with the CPU renderer (as without OpenGL 4.3)");
    parser.addOptions({view, light, mode, screenshot, add, lp, cpu});
    parser.process(app);

    StudioOptions o;
    const QStringList positional = parser.positionalArguments();
    if (positional.size() > 1) usageError("give one project folder, not " + QString::number(positional.size()));
    if (!positional.isEmpty()) o.project = positional.front();
    o.view = parser.value(view);
    if (parser.isSet(light)) {
        const QStringList parts = parser.value(light).split(',');
        bool ok = parts.size() == 3;
        Eigen::Vector3d l;
        for (int i = 0; ok && i < 3; ++i) l[i] = parts[i].toDouble(&ok);
        if (!ok || l.norm() == 0) usageError("--light takes three numbers X,Y,Z, not all zero, e.g. --light 0.3,0.4,0.87");
        o.light = l.normalized();
    }
    if (parser.isSet(mode)) {
        auto m = parseMode(parser.value(mode).toStdString());
        if (!m) usageError("--mode " + parser.value(mode) + " is not one of " + QString::fromStdString(modeNameList()));
        o.mode = *m;
    }
    o.screenshot = parser.value(screenshot);
    o.add = parser.values(add);
    o.lp = parser.value(lp);
    o.cpu = parser.isSet(cpu);
    if (!o.screenshot.isEmpty() && o.project.isEmpty()) usageError("--screenshot needs a project folder");
    if (!o.add.isEmpty() && o.project.isEmpty()) usageError("--add needs a project folder");
    return o;
}

}  // namespace relume::studio
