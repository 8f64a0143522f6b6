#pragma once
// What happens to a shot once it is staged in the project: registered (journalled) first, then
// its light from the sphere, its projection, the incremental refit, a render from the view, the
// coverage verdict and the next light to take, each stage timed. Runs on the engine's thread
// (whoever owns the Session), not the camera thread.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "capture/staging.h"
#include "model/light.h"
#include "pipeline/session.h"

namespace relume::pipeline {

struct ShotTimes {
    double download = 0;    // camera to staged (or watch folder to staged)
    double registered = 0;  // staged to journalled
    double light = 0;       // decode and sphere
    double projection = 0;  // samples and the moments' update (and propagation's loans)
    double refit = 0;       // the per-vertex solve
    double render = 0;      // the relit view
    double suggest = 0;     // coverage and the next light
    double total() const { return download + registered + light + projection + refit + render + suggest; }
};

struct ShotReport {
    int photoId = -1;
    std::string file;               // the camera's name
    std::uint64_t bytes = 0;
    std::optional<LightDetection> light;
    ShotTimes times;
    std::optional<ViewCoverage> coverage;
    std::optional<model::AzimuthElevation> next;  // the suggested light, view frame
    Status status;                  // a stage that failed (the shot itself is kept in the project)
    std::vector<std::string> notes;
};

struct ShotOptions {
    bool render = true;
    // The render's longer side, pixels: the screen's, not the photo's (a 24-megapixel relit frame
    // would cost seconds and show nothing more). 0: the photo's own size.
    int renderLongSide = 1600;
    std::optional<std::filesystem::path> renderTo;  // PNG of the latest render
    bool suggest = true;
};

class ShotProcessor {
public:
    ShotProcessor(Session& session, ShotOptions options = {}) : m_session(session), m_options(std::move(options)) {}

    // Journals a staged file as a photo of its view (fast; do it for every waiting shot first).
    Expected<int> registerShot(const capture::StagedFile& staged);
    // Light → projection → refit → render → coverage → suggestion, for a registered photo.
    ShotReport process(int photoId, const Job& job = Job::quiet());

    // The latest render (linear RGBA), empty before the first.
    const cv::Mat& lastRender() const { return m_lastRender; }

private:
    Session& m_session;
    ShotOptions m_options;
    cv::Mat m_lastRender;
};

}  // namespace relume::pipeline
