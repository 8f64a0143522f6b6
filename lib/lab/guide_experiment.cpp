#include "lab/guide_experiment.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <Eigen/Geometry>
#include <opencv2/imgproc.hpp>
#include <random>

#include "io/atomic_file.h"
#include "io/image_io.h"
#include "io/lp_file.h"
#include "io/mesh_io.h"
#include "io/ply_export.h"
#include "model/light.h"
#include "pipeline/session.h"
#include "pipeline/validation.h"
#include "synth/acquisition.h"

namespace relume::lab {
using namespace relume::pipeline;
namespace fs = std::filesystem;

namespace {

struct Dome {
    model::Camera view;
    std::vector<fs::path> photos, controls;
    std::vector<Eigen::Vector3d> lights;  // world, per dome photo
    fs::path lp, mesh;
};

Expected<Dome> writeDome(const fs::path& folder, const GuideExperimentSpec& spec, const Job& job) {
    synth::AcquisitionSpec a;
    a.width = spec.width;
    a.height = spec.height;
    a.fitLights = spec.domeLights;
    a.controlLights = spec.controlLights;
    a.chromeSphere = false;
    a.seed = spec.seed;
    if (spec.lamp == GuideExperimentSpec::Lamp::HandHeld) {  // where a hand can hold the lamp
        a.minElevationDeg = spec.minElevationDeg;
        a.maxElevationDeg = 90;
    }
    auto files = synth::writeAcquisition(folder / "dome", *spec.mesh, *spec.material, a, job);
    if (!files) return std::unexpected(files.error());
    auto lp = io::readLp(files->lights);
    if (!lp) return std::unexpected(lp.error());
    Dome d{files->view, files->fitPhotos, files->controlPhotos, {}, files->lights, folder / "mesh.ply"};
    for (const auto& p : d.photos) {
        const auto* e = lp->find(p.filename().string());
        if (!e) return fail("the dome's .lp has no light for " + p.filename().string());
        d.lights.push_back(model::lpToWorld(e->light, d.view));
    }
    if (auto st = io::writeMeshPly(d.mesh, *spec.mesh); !st) return std::unexpected(st.error());
    return d;
}

// Farthest-point order: starting from `taken`, each next light the one whose nearest taken light
// is farthest away.
std::vector<int> uniformOrder(const std::vector<Eigen::Vector3d>& lights, std::vector<int> taken, int count) {
    while (static_cast<int>(taken.size()) < count) {
        int best = -1;
        double bestDistance = -1;
        for (int i = 0; i < static_cast<int>(lights.size()); ++i) {
            if (std::find(taken.begin(), taken.end(), i) != taken.end()) continue;
            double nearest = std::numeric_limits<double>::max();
            for (int t : taken) nearest = std::min(nearest, std::acos(std::clamp(lights[i].dot(lights[t]), -1.0, 1.0)));
            if (nearest > bestDistance) bestDistance = nearest, best = i;
        }
        taken.push_back(best);
    }
    return taken;
}

// A project with the control photos; photos are added one by one.
struct Run {
    std::optional<Session> session;
    int view = 0;
};

Expected<Run> startRun(const fs::path& folder, const Dome& d, const Job& job) {
    std::error_code ec;
    fs::remove_all(folder, ec);
    auto s = Session::create(folder, d.mesh);
    if (!s) return std::unexpected(s.error());
    auto view = s->addView(d.view, "dome");
    if (!view) return std::unexpected(view.error());
    if (auto r = s->addPhotos(*view, d.controls, LightSource{std::nullopt, d.lp}, model::PhotoRole::Control, job); !r)
        return std::unexpected(r.error());
    Run run;
    run.session.emplace(std::move(*s));
    run.view = *view;
    return run;
}

Status addPhoto(Run& run, const Dome& d, int index, const Job& job) {
    auto r = run.session->addPhotos(run.view, {d.photos[index]}, LightSource{std::nullopt, d.lp}, model::PhotoRole::Fit, job);
    if (!r) return std::unexpected(r.error());
    return {};
}

Expected<double> controlPsnr(Run& run, const Job& job) {
    auto fit = run.session->fit(job);
    if (!fit) return std::unexpected(fit.error());
    auto v = validate(*run.session, *fit, {}, job);
    if (!v) return std::unexpected(v.error());
    return v->meanPsnrSrgb;
}

// Whether the curves are measured at this photo count.
bool measuredAt(const GuideExperimentSpec& spec, int photos) {
    if (photos < spec.startLights) return false;
    return spec.checkpoints.empty() ||
           std::find(spec.checkpoints.begin(), spec.checkpoints.end(), photos) != spec.checkpoints.end();
}

// The curve of a fixed order (its first startLights photos, then one at a time).
Expected<GuideCurve> runOrder(const fs::path& folder, const Dome& d, const GuideExperimentSpec& spec,
                              const std::vector<int>& order, std::string name, const Job& job) {
    auto run = startRun(folder, d, job);
    if (!run) return std::unexpected(run.error());
    GuideCurve c{std::move(name), {}};
    for (int k = 0; k < spec.maxPhotos; ++k) {
        job.checkCancelled();
        if (auto st = addPhoto(*run, d, order[k], job); !st) return std::unexpected(st.error());
        if (!measuredAt(spec, k + 1)) continue;
        auto psnr = controlPsnr(*run, job);
        if (!psnr) return std::unexpected(psnr.error());
        c.psnr.push_back(*psnr);
    }
    return c;
}

// `direction` turned by `degrees` about a random axis perpendicular to it.
Eigen::Vector3d turnedAtRandom(const Eigen::Vector3d& direction, double degrees, std::mt19937& rng) {
    std::uniform_real_distribution<double> uniform(0.0, 2.0 * std::numbers::pi);
    Eigen::Vector3d a = direction.unitOrthogonal();
    const Eigen::Vector3d axis = Eigen::AngleAxisd(uniform(rng), direction) * a;
    return Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, axis) * direction;
}

// A guided order: from the start set, each next photo the unused dome light `choose` names, with
// the run's samples up to date.
using ChooseNext = std::function<Expected<int>(Run& run, const std::vector<bool>& used)>;
Expected<GuideCurve> runGuided(const fs::path& folder, const Dome& d, const GuideExperimentSpec& spec,
                               const std::vector<int>& start, std::string name, const ChooseNext& choose,
                               const Job& job) {
    auto run = startRun(folder, d, job);
    if (!run) return std::unexpected(run.error());
    std::vector<bool> used(d.lights.size(), false);
    for (int i : start) {
        if (auto st = addPhoto(*run, d, i, job); !st) return std::unexpected(st.error());
        used[i] = true;
    }
    GuideCurve c{std::move(name), {}};
    for (int k = spec.startLights;; ++k) {
        job.checkCancelled();
        if (measuredAt(spec, k)) {
            auto psnr = controlPsnr(*run, job);
            if (!psnr) return std::unexpected(psnr.error());
            c.psnr.push_back(*psnr);
        }
        if (k == spec.maxPhotos) break;
        if (auto s = run->session->updateSamples(job); !s) return std::unexpected(s.error());
        auto next = choose(*run, used);
        if (!next) return std::unexpected(next.error());
        used[*next] = true;
        if (auto st = addPhoto(*run, d, *next, job); !st) return std::unexpected(st.error());
    }
    return c;
}

// The paper's loop with a hand-held lamp: each next photo where a free suggestion (relume
// suggest without candidates, its defaults) sends the lamp: the unused dense direction nearest
// to the suggestion turned spec.handErrorDeg at random. offsets: suggestion to lamp, degrees.
Expected<GuideCurve> runHandHeld(const fs::path& folder, const Dome& d, const GuideExperimentSpec& spec,
                                 const std::vector<int>& start, std::vector<double>& offsets, const Job& job) {
    std::mt19937 rng(spec.seed * 7919 + 17);
    suggest::SuggestOptions options = spec.suggest;
    options.minElevationDeg = spec.minElevationDeg;
    options.measure = suggest::SuggestMeasure::Coverage;  // relume suggest's default without candidates
    const ChooseNext lamp = [&](Run& run, const std::vector<bool>& used) -> Expected<int> {
        auto ranked = suggest::suggestLights(run.session->mesh(), run.session->store(), d.view, options, std::nullopt, job);
        if (!ranked) return std::unexpected(ranked.error());
        const Eigen::Vector3d wanted = ranked->ranked.front().light.world;
        const Eigen::Vector3d aimed = turnedAtRandom(wanted, spec.handErrorDeg, rng);
        int next = -1;
        for (int i = 0; i < static_cast<int>(d.lights.size()); ++i)
            if (!used[i] && (next < 0 || d.lights[i].dot(aimed) > d.lights[next].dot(aimed))) next = i;
        offsets.push_back(std::acos(std::clamp(d.lights[next].dot(wanted), -1.0, 1.0)) * 180.0 / std::numbers::pi);
        return next;
    };
    return runGuided(folder, d, spec, start, "hand-held", lamp, job);
}

// A suggested order: from the start set, each next photo the best-ranked remaining dome light.
Expected<GuideCurve> runSuggested(const fs::path& folder, const Dome& d, const GuideExperimentSpec& spec,
                                  const suggest::SuggestOptions& options, std::string name,
                                  const std::vector<int>& start, const Job& job) {
    const ChooseNext best = [&](Run& run, const std::vector<bool>& used) -> Expected<int> {
        std::vector<suggest::Candidate> candidates;
        for (std::size_t i = 0; i < d.lights.size(); ++i)
            if (!used[i]) candidates.push_back({d.lights[i], d.photos[i].filename().string(), static_cast<int>(i)});
        auto ranked = suggest::suggestLights(run.session->mesh(), run.session->store(), d.view, options, candidates, job);
        if (!ranked) return std::unexpected(ranked.error());
        return ranked->ranked.front().light.index;
    };
    return runGuided(folder, d, spec, start, std::move(name), best, job);
}

int withinHalfDb(const GuideCurve& c, const std::vector<int>& photos, double target) {
    for (std::size_t k = 0; k < c.psnr.size(); ++k)
        if (c.psnr[k] >= target - 0.5) return photos[k];
    return 0;
}

}  // namespace

const GuideCurve& GuideResult::curve(const std::string& order) const {
    for (const auto& c : curves)
        if (c.order == order) return c;
    static const GuideCurve kNone;
    return kNone;
}

double GuideResult::psnrAt(const std::string& order, int photoCount) const {
    const auto& c = curve(order);
    for (std::size_t k = 0; k < photos.size() && k < c.psnr.size(); ++k)
        if (photos[k] == photoCount) return c.psnr[k];
    return std::numeric_limits<double>::quiet_NaN();
}

Expected<GuideResult> runGuideExperiment(const fs::path& folder, const GuideExperimentSpec& spec, const Job& job) {
    if (spec.startLights < 1 || spec.maxPhotos > spec.domeLights || spec.maxPhotos < spec.startLights)
        return fail("the guide experiment needs 1 ≤ start lights ≤ photos ≤ dome lights");
    job.report(0.0, "rendering the dome");
    auto dome = writeDome(folder, spec, Job::quiet());
    if (!dome) return std::unexpected(dome.error());
    GuideResult r;
    r.name = spec.name;
    const bool hand = spec.lamp == GuideExperimentSpec::Lamp::HandHeld;
    r.lamp = hand ? "hand-held" : "dome";
    for (int n = spec.startLights; n <= spec.maxPhotos; ++n)
        if (measuredAt(spec, n)) r.photos.push_back(n);

    // The same start for every order: the light nearest the view axis, then farthest-point.
    int axis = 0;
    const Eigen::Vector3d towardsCamera = (dome->view.center() - Eigen::Vector3d::Zero()).normalized();
    for (int i = 1; i < static_cast<int>(dome->lights.size()); ++i)
        if (dome->lights[i].dot(towardsCamera) > dome->lights[axis].dot(towardsCamera)) axis = i;
    const std::vector<int> start = uniformOrder(dome->lights, {axis}, spec.startLights);
    const int total = (hand ? 2 : 3) + spec.randomOrders + 1;
    int done = 0;
    auto progress = [&](const std::string& what) { job.report(static_cast<double>(done++) / total, what); };

    if (hand) {
        progress("hand-held lamp, free suggestions");
        std::vector<double> offsets;
        auto guided = runHandHeld(folder / "hand-held.relume", *dome, spec, start, offsets, job);
        if (!guided) return std::unexpected(guided.error());
        r.curves.push_back(std::move(*guided));
        if (!offsets.empty()) {
            std::sort(offsets.begin(), offsets.end());
            r.medianLampOffsetDeg = offsets[offsets.size() / 2];
        }
    } else {
        progress("suggested order");
        auto suggested = runSuggested(folder / "suggested.relume", *dome, spec, spec.suggest, "suggested", start, job);
        if (!suggested) return std::unexpected(suggested.error());
        r.curves.push_back(std::move(*suggested));
        progress("suggested order, the paper's measure");
        suggest::SuggestOptions paper = spec.suggest;
        paper.measure = suggest::SuggestMeasure::Reflection;
        auto reflection = runSuggested(folder / "reflection.relume", *dome, spec, paper, "suggested reflection", start, job);
        if (!reflection) return std::unexpected(reflection.error());
        r.curves.push_back(std::move(*reflection));
    }

    std::vector<int> rest;
    for (int i = 0; i < static_cast<int>(dome->lights.size()); ++i)
        if (std::find(start.begin(), start.end(), i) == start.end()) rest.push_back(i);
    std::vector<GuideCurve> randoms;
    for (int seed = 1; seed <= spec.randomOrders; ++seed) {
        progress("random order " + std::to_string(seed));
        std::vector<int> order = start, shuffled = rest;
        std::mt19937 rng(spec.seed * 1000 + static_cast<unsigned>(seed));
        std::shuffle(shuffled.begin(), shuffled.end(), rng);
        order.insert(order.end(), shuffled.begin(), shuffled.end());
        auto c = runOrder(folder / ("random" + std::to_string(seed) + ".relume"), *dome, spec, order,
                          "random " + std::to_string(seed), job);
        if (!c) return std::unexpected(c.error());
        randoms.push_back(*c);
        r.curves.push_back(std::move(*c));
    }
    GuideCurve median{"random median", {}};
    for (std::size_t k = 0; k < r.photos.size(); ++k) {
        std::vector<double> values;
        for (const auto& c : randoms) values.push_back(c.psnr[k]);
        std::sort(values.begin(), values.end());
        median.psnr.push_back(values.size() % 2 ? values[values.size() / 2]
                                                : 0.5 * (values[values.size() / 2 - 1] + values[values.size() / 2]));
    }
    r.curves.push_back(median);

    progress("uniform order");
    auto uniform = runOrder(folder / "uniform.relume", *dome, spec, uniformOrder(dome->lights, start, spec.maxPhotos),
                            "uniform", job);
    if (!uniform) return std::unexpected(uniform.error());
    r.curves.push_back(std::move(*uniform));

    if (!spec.allLights) {
        job.report(1.0, "guide experiment");
        return r;
    }
    progress("every dome light");
    auto all = startRun(folder / "all.relume", *dome, job);
    if (!all) return std::unexpected(all.error());
    if (auto added = all->session->addPhotos(all->view, dome->photos, LightSource{std::nullopt, dome->lp},
                                             model::PhotoRole::Fit, job); !added)
        return std::unexpected(added.error());
    auto psnr = controlPsnr(*all, job);
    if (!psnr) return std::unexpected(psnr.error());
    r.allLightsPsnr = *psnr;
    r.suggestedWithinHalfDb = withinHalfDb(r.curve(hand ? "hand-held" : "suggested"), r.photos, r.allLightsPsnr);
    r.reflectionWithinHalfDb = withinHalfDb(r.curve("suggested reflection"), r.photos, r.allLightsPsnr);
    r.medianRandomWithinHalfDb = withinHalfDb(r.curve("random median"), r.photos, r.allLightsPsnr);
    r.uniformWithinHalfDb = withinHalfDb(r.curve("uniform"), r.photos, r.allLightsPsnr);
    job.report(1.0, "guide experiment");
    return r;
}

Status writeGuideCsv(const fs::path& path, const GuideResult& r) {
    std::string text = "photos";
    for (const auto& c : r.curves) text += "," + c.order;
    text += "\n";
    for (std::size_t k = 0; k < r.photos.size(); ++k) {
        text += std::to_string(r.photos[k]);
        for (const auto& c : r.curves) {
            char value[32];
            std::snprintf(value, sizeof value, ",%.3f", c.psnr[k]);
            text += value;
        }
        text += "\n";
    }
    return io::writeFileAtomic(path, text);
}

Status writeGuidePlot(const fs::path& path, const GuideResult& r) {
    const int width = 900, height = 560, left = 70, right = 20, top = 30, bottom = 50;
    cv::Mat plot(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    double low = r.allLightsPsnr, high = r.allLightsPsnr;
    for (const auto& c : r.curves)
        for (double v : c.psnr) low = std::min(low, v), high = std::max(high, v);
    low = std::floor(low) - 1, high = std::ceil(high) + 1;
    const auto px = [&](double photos, double psnr) {
        const double x = left + (photos - r.photos.front()) / std::max(1, r.photos.back() - r.photos.front()) * (width - left - right);
        const double y = top + (high - psnr) / (high - low) * (height - top - bottom);
        return cv::Point(static_cast<int>(x), static_cast<int>(y));
    };
    cv::rectangle(plot, cv::Point(left, top), cv::Point(width - right, height - bottom), cv::Scalar(0, 0, 0), 1);
    for (double v = low; v <= high; v += 1.0) {
        cv::line(plot, px(r.photos.front(), v), px(r.photos.back(), v), cv::Scalar(230, 230, 230), 1);
        cv::putText(plot, std::to_string(static_cast<int>(v)), px(r.photos.front(), v) + cv::Point(-30, 4),
                    cv::FONT_HERSHEY_PLAIN, 1.0, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    for (int n : r.photos)
        if (n % 5 == 0)
            cv::putText(plot, std::to_string(n), px(n, low) + cv::Point(-8, 20), cv::FONT_HERSHEY_PLAIN, 1.0,
                        cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(plot, "photos", cv::Point(width / 2 - 30, height - 10), cv::FONT_HERSHEY_PLAIN, 1.2, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(plot, "control PSNR (dB, sRGB) - " + r.name + (r.lamp == "dome" ? "" : ", hand-held lamp"), cv::Point(left, 20), cv::FONT_HERSHEY_PLAIN, 1.2, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    cv::line(plot, px(r.photos.front(), r.allLightsPsnr), px(r.photos.back(), r.allLightsPsnr), cv::Scalar(120, 120, 120), 1);
    cv::line(plot, px(r.photos.front(), r.allLightsPsnr - 0.5), px(r.photos.back(), r.allLightsPsnr - 0.5), cv::Scalar(190, 190, 190), 1);
    int legend = 0;
    for (const auto& c : r.curves) {
        cv::Scalar colour(200, 200, 200);
        int thickness = 1;
        if (c.order == "suggested" || c.order == "hand-held") colour = cv::Scalar(220, 40, 40), thickness = 2;  // RGB: red
        else if (c.order == "suggested reflection") colour = cv::Scalar(230, 150, 30), thickness = 2;  // orange
        else if (c.order == "random median") colour = cv::Scalar(40, 40, 220), thickness = 2;
        else if (c.order == "uniform") colour = cv::Scalar(40, 160, 40), thickness = 2;
        for (std::size_t k = 1; k < c.psnr.size(); ++k)
            cv::line(plot, px(r.photos[k - 1], c.psnr[k - 1]), px(r.photos[k], c.psnr[k]), colour, thickness, cv::LINE_AA);
        if (thickness == 2) {
            const cv::Point at(width - right - 240, height - bottom - 90 + 20 * legend++);
            cv::line(plot, at, at + cv::Point(25, 0), colour, 2);
            cv::putText(plot, c.order, at + cv::Point(32, 5), cv::FONT_HERSHEY_PLAIN, 1.1, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
        }
    }
    return io::writePng8(path, plot);
}

}  // namespace relume::lab
