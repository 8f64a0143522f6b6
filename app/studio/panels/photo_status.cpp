#include "panels/photo_status.h"

namespace relume::studio {

PhotoState photoState(const model::Photo& p) {
    if (p.role == model::PhotoRole::Skipped) return PhotoState::Skipped;
    if (p.status == model::PhotoStatus::Failed || (p.lightSource != model::LightSource::None && !p.lightLp &&
                                                    p.lightStatus == model::LightStatus::Failed))
        return PhotoState::Failed;
    if (p.role == model::PhotoRole::Control) return PhotoState::Control;
    if (p.lightLp && p.lightStatus == model::LightStatus::Doubtful) return PhotoState::Doubtful;
    if (p.status == model::PhotoStatus::Projected) return PhotoState::Projected;
    if (p.lightLp) return PhotoState::LightFound;
    return PhotoState::New;
}

QString photoStateName(PhotoState s) {
    switch (s) {
    case PhotoState::New: return "new";
    case PhotoState::LightFound: return "light found";
    case PhotoState::Doubtful: return "doubtful";
    case PhotoState::Failed: return "failed";
    case PhotoState::Projected: return "projected";
    case PhotoState::Control: return "control";
    case PhotoState::Skipped: return "skipped";
    }
    return "new";
}

QColor photoStateColour(PhotoState s) {
    switch (s) {
    case PhotoState::New: return QColor(160, 160, 160);
    case PhotoState::LightFound: return QColor(120, 190, 255);
    case PhotoState::Doubtful: return QColor(255, 165, 0);
    case PhotoState::Failed: return QColor(230, 60, 60);
    case PhotoState::Projected: return QColor(80, 200, 110);
    case PhotoState::Control: return QColor(70, 130, 255);
    case PhotoState::Skipped: return QColor(110, 110, 110);
    }
    return Qt::gray;
}

}  // namespace relume::studio
