#pragma once
// relume-studio's command line (`relume-studio --help`).
#include <QStringList>
#include <optional>

#include <Eigen/Core>

#include "viewport/display_modes.h"

class QCoreApplication;

namespace relume::studio {

struct StudioOptions {
    QString project;
    QString view;                          // name or index; default: the first
    std::optional<Eigen::Vector3d> light;  // the view's frame (x right, y up, z to the camera)
    DisplayMode mode = DisplayMode::Relit;
    QString screenshot;                    // draw one frame there and exit
    QStringList add;                       // photos to add at start, one command each
    QString lp;                            // their lights
    bool cpu = false;                      // the CPU renderer draws the viewport
};

// Parses the arguments; on a mistake or --help/--version it prints and exits (Qt's parser).
StudioOptions parseStudioOptions(const QCoreApplication& app);

}  // namespace relume::studio
