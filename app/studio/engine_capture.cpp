// The Engine's part of a tethered capture: the camera thread's files become photos on the worker
// (pipeline/capture_run.h), where the session lives.
#include <QMetaObject>
#include <cstdio>

#include "engine.h"
#include "model/light.h"
#include "pipeline/capture_run.h"
#include "pipeline/session.h"

namespace relume::studio {
namespace {

QString shotSummary(const pipeline::ShotReport& r) {
    if (!r.status) return QString::fromStdString(r.status.error().message);
    QString text;
    if (r.light && r.light->lightLp) {
        const auto ae = model::azimuthElevation(*r.light->lightLp);
        char buf[96];
        std::snprintf(buf, sizeof buf, "light az %.0f° el %.0f° (%s)", ae.azimuthDeg, ae.elevationDeg,
                      model::lightStatusName(r.light->status));
        text = buf;
    } else if (r.light) {
        text = QString("light ") + model::lightStatusName(r.light->status);
    }
    char times[128];
    std::snprintf(times, sizeof times, "; download %.2f s, light %.2f s, projection %.2f s, refit %.2f s",
                  r.times.download, r.times.light, r.times.projection, r.times.refit);
    text += times;
    for (const auto& n : r.notes) text += "; " + QString::fromStdString(n);
    return text;
}

}  // namespace

void Engine::startCapture(int view) {
    post("start capture", [this, view](const Job&) -> Status {
        if (view < 0 || static_cast<std::size_t>(view) >= m_session->project().views.size())
            return fail(ErrorCode::NotFound, "no view " + std::to_string(view) + " to capture into");
        pipeline::ShotOptions options;
        options.render = false;   // the viewport draws the new model itself
        options.suggest = false;  // the studio asks for the next light once the queue is idle
        pipeline::RunOutput out;
        out.shot = [this](const pipeline::ShotReport& r) {
            emit shotProcessed(r.photoId, QString::fromStdString(r.file), shotSummary(r), static_cast<bool>(r.status));
        };
        out.notRegistered = [this](const capture::StagedFile& f, const Error& e) {
            emit notice(2, QString::fromStdString(f.originalName + " was downloaded but not registered: " + e.message +
                                                  " (it waits in " + f.path.string() + " and is taken at the next capture)"));
        };
        out.skipped = [this](int, const std::string& note) { emit notice(0, QString::fromStdString(note)); };
        m_capture = std::make_unique<pipeline::CaptureRun>(*m_session, options, out);
        const capture::Recovery r = m_capture->recover();
        if (!r.complete.empty() || !r.partialsRemoved.empty())
            emit notice(1, QString("recovered %1 complete shot(s) an earlier capture left; %2 cut-off download(s) removed "
                                   "(the camera's card keeps them)")
                               .arg(r.complete.size())
                               .arg(r.partialsRemoved.size()));
        m_capture->handle(capture::ShotFinished{-1, 0, {}, 0});
        return {};
    }, true, false);
}

void Engine::captureEvent(const capture::CaptureEvent& event) {
    post("capture", [this, event](const Job& job) -> Status {
        if (!m_capture) return fail("no capture is running: connect the camera first");
        m_capture->handle(event, job);
        return {};
    }, true, false);
}

void Engine::stopCapture() {
    post("stop capture", [this](const Job&) -> Status {
        m_capture.reset();
        return {};
    }, true, false);
}

}  // namespace relume::studio
