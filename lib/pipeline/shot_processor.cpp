#include "pipeline/shot_processor.h"

#include <algorithm>
#include <chrono>

#include "io/image_io.h"
#include "model/light.h"

namespace relume::pipeline {
using Clock = std::chrono::steady_clock;

namespace {
double since(Clock::time_point& t) {
    const auto now = Clock::now();
    const double s = std::chrono::duration<double>(now - t).count();
    t = now;
    return s;
}
}  // namespace

Expected<int> ShotProcessor::registerShot(const capture::StagedFile& staged) {
    return m_session.registerCapture(staged.view, staged.path, staged.originalName);
}

ShotReport ShotProcessor::process(int photoId, const Job& job) {
    ShotReport r;
    r.photoId = photoId;
    const model::Photo* photo = m_session.project().findPhoto(photoId);
    if (!photo) {
        r.status = fail(ErrorCode::NotFound, "no photo " + std::to_string(photoId));
        return r;
    }
    r.file = photo->originalName;
    const int view = photo->view;
    auto t = Clock::now();
    io::LinearImage decoded;
    auto light = m_session.captureLight(photoId, &decoded, job);
    r.times.light = since(t);
    if (!light) {
        r.status = std::unexpected(light.error());
        return r;
    }
    r.light = *light;
    if (light->status != model::LightStatus::Ok) {
        r.notes.push_back(light->message.empty() ? "the light is doubtful: the shot waits for it to be checked"
                                                 : light->message);
        return r;
    }
    if (!m_session.viewAligned(view)) {
        std::size_t waiting = 0;  // the view's fit photos, all left out until it is aligned
        for (const auto& q : m_session.project().photos) waiting += q.view == view && q.role == model::PhotoRole::Fit;
        r.notes.push_back(m_session.unalignedNote(view, waiting, "fit"));
        return r;
    }
    // The projection's end is the fit's start: the session reports "fitting" then.
    auto fitStart = Clock::now();
    bool fitting = false;
    const Job timed = job.alsoReporting([&](double, const std::string& stage) {
        if (!fitting && stage == "fitting") {
            fitting = true;
            fitStart = Clock::now();
        }
    });
    auto fitted = m_session.ingest(photoId, timed, &decoded.rgb);
    decoded = {};  // a 24-megapixel float image is 300 MB
    const auto done = Clock::now();
    r.times.projection = std::chrono::duration<double>((fitting ? fitStart : done) - t).count();
    r.times.refit = fitting ? std::chrono::duration<double>(done - fitStart).count() : 0;
    t = done;
    if (!fitted) {
        r.status = std::unexpected(fitted.error());
        return r;
    }
    const model::Camera& camera = m_session.project().views[view].camera;
    if (m_options.render) {
        const Eigen::Vector3d world = *model::worldLight(m_session.project(), *m_session.project().findPhoto(photoId));
        const int longSide = std::max(camera.width, camera.height);
        const model::Camera screen = m_options.renderLongSide > 0 && longSide > m_options.renderLongSide
                                       ? camera.scaled(static_cast<double>(m_options.renderLongSide) / longSide)
                                       : camera;
        auto frame = m_session.renderRelit(*fitted, screen, world, {}, job);
        m_lastRender = frame.rgba;
        if (m_options.renderTo)
            if (auto st = io::writeSrgbPng(*m_options.renderTo, frame.rgba); !st)
                r.notes.push_back("the render was not written: " + st.error().message);
        r.times.render = since(t);
    }
    if (m_options.suggest) {
        r.coverage = m_session.coverage(view, *fitted, job);
        auto next = m_session.suggestLight(view, {}, job);
        if (next && !next->result.ranked.empty())
            r.next = model::azimuthElevation(model::worldToLp(next->result.ranked.front().light.world, camera));
        else if (!next)
            r.notes.push_back("no next light: " + next.error().message);
        r.times.suggest = since(t);
    }
    return r;
}

}  // namespace relume::pipeline
