#pragma once
// What the photos dock says about each photo, in the operator's words and colours.
#include <QColor>
#include <QString>

#include "model/project.h"

namespace relume::studio {

enum class PhotoState { New, LightFound, Doubtful, Failed, Projected, Control, Skipped };

PhotoState photoState(const model::Photo& p);
QString photoStateName(PhotoState s);  // "new", "light found", "doubtful", "failed", "projected", "control", "skipped"
QColor photoStateColour(PhotoState s);

}  // namespace relume::studio
