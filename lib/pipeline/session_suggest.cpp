// Session: the next light for a view (docs/method.md "Next light").
#include <cmath>
#include <limits>

#include "io/lp_file.h"
#include "model/light.h"
#include "pipeline/session.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

Expected<SuggestReport> Session::suggestLight(int view, const SuggestRequest& request, const Job& outer) {
    const Job job = withProgressEvents(outer);
    if (view < 0 || static_cast<std::size_t>(view) >= m_project.views.size()) return fail("no view " + std::to_string(view));
    if (auto st = requireAligned(view); !st) return std::unexpected(st.error());
    const model::Camera camera = m_project.views[view].camera;  // a copy: updateSamples below may commit
    SuggestReport report;
    std::optional<std::vector<suggest::Candidate>> candidates;
    if (request.candidates) {
        auto lp = io::readLp(*request.candidates);
        if (!lp) return failWithContext(lp.error(), "the candidate lights: ");
        candidates.emplace();
        for (std::size_t i = 0; i < lp->entries.size(); ++i) {
            const Eigen::Vector3d world = model::lpToWorld(lp->entries[i].light, camera);
            bool used = false;
            for (const auto& p : m_project.photos)
                if (const auto l = model::worldLight(m_project, p); l && l->dot(world) > std::cos(1.0 * std::numbers::pi / 180.0))
                    used = true;
            if (request.excludeUsed && used) continue;
            candidates->push_back({world, lp->entries[i].baseName, static_cast<int>(i)});
        }
        if (candidates->empty())
            return fail(ErrorCode::NothingLeft, "every candidate direction of " + request.candidates->string() +
                                                    " was already used (keep the used ones, or give other candidates)",
                        {-1, m_project.views[view].name, request.candidates->string()});
    }
    auto samples = updateSamples(job);
    if (!samples) return std::unexpected(samples.error());
    if (m_store.keptCount() == 0 && !candidates) {
        // Nothing measured yet: every gap is the whole range. A first set spread around the view.
        report.notes.push_back("no photo with samples yet: a first set of five lights at 45° elevation around the "
                               "view, ranked by how much of the view they light");
        candidates.emplace();
        for (int k = 0; k < 5; ++k) {
            const double azimuth = 2.0 * std::numbers::pi * k / 5.0, elevation = std::numbers::pi / 4;
            const Eigen::Vector3d lp(std::cos(azimuth) * std::cos(elevation), std::sin(azimuth) * std::cos(elevation),
                                     std::sin(elevation));
            candidates->push_back({model::lpToWorld(lp, camera), "first set " + std::to_string(k + 1), -1});
        }
    }
    suggest::SuggestOptions options = request.options;
    options.depthMapSize = std::min(options.depthMapSize, m_project.settings.depthMapSize);
    options.measure = request.measure.value_or(request.candidates ? suggest::SuggestMeasure::LightAngle
                                                                  : suggest::SuggestMeasure::Coverage);
    options.minElevationDeg = request.minElevationDeg.value_or(
        request.candidates ? std::numeric_limits<double>::quiet_NaN() : SuggestRequest::kHandHeldMinElevationDeg);
    auto result = suggest::suggestLights(m_mesh, m_store, camera, options, candidates, job,
                                         m_engine.scorer());
    if (!result) return std::unexpected(result.error());
    report.result = std::move(*result);
    // (Without a limit nothing is moved or left out.)
    const auto limit = [&] { return std::to_string(static_cast<int>(std::lround(options.minElevationDeg))); };
    if (report.result.movedUp > 0)
        report.notes.push_back(std::to_string(report.result.movedUp) + " of the directions the vertices ask for lie below " +
                               limit() + "° elevation, out of a lamp's reach: moved up to " + limit() +
                               "° (the lowest elevation can be set)");
    if (report.result.leftOut > 0)
        report.notes.push_back(std::to_string(report.result.leftOut) + " candidate(s) below " + limit() +
                               "° elevation left out (the lowest elevation can be set)");
    return report;
}

}  // namespace relume::pipeline
