// `relume suggest`: where to put the lamp next for a view (docs/method.md "Next light").
#include <cstdio>
#include <iostream>
#include <optional>

#include "cli_common.h"
#include "model/light.h"
#include "pipeline/session.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct SuggestArgs {
    std::string project, view, candidates, measure;
    int count = 3;
    std::optional<double> minElevation;
    bool excludeUsed = false, json = false;
};

Status runSuggest(const SuggestArgs& a, const GlobalOptions& g) {
    if (a.count < 1) return fail("--count must be at least 1");
    if (a.excludeUsed && a.candidates.empty()) return fail("--exclude-used needs --candidates");
    auto device = openDevice(g);  // declared first: it outlives the session
    if (!device) return std::unexpected(device.error());
    auto s = openSession(a.project, Access::Read, g);
    if (!s) return std::unexpected(s.error());
    if (auto st = useDevice(*s, *device, g); !st) return st;
    auto view = s->resolveView(a.view);
    if (!view) return std::unexpected(view.error());
    pipeline::SuggestRequest request;
    if (!a.candidates.empty()) request.candidates = fs::path(a.candidates);
    request.excludeUsed = a.excludeUsed;
    request.minElevationDeg = a.minElevation;
    if (a.measure == "reflection") request.measure = suggest::SuggestMeasure::Reflection;
    if (a.measure == "light") request.measure = suggest::SuggestMeasure::LightAngle;
    if (a.measure == "coverage") request.measure = suggest::SuggestMeasure::Coverage;
    auto report = s->suggestLight(*view, request, makeJob(g));
    if (!report) return std::unexpected(report.error());
    const model::Camera& camera = s->project().views[static_cast<std::size_t>(*view)].camera;
    json list = json::array();
    const auto& ranked = report->result.ranked;
    for (std::size_t i = 0; i < ranked.size() && static_cast<int>(i) < a.count; ++i) {
        const auto& r = ranked[i];
        const Eigen::Vector3d lp = model::worldToLp(r.light.world, camera);
        const auto ae = model::azimuthElevation(lp);
        json item = {{"light_lp", {lp.x(), lp.y(), lp.z()}},
                     {"light_world", {r.light.world.x(), r.light.world.y(), r.light.world.z()}},
                     {"azimuth_deg", ae.azimuthDeg},
                     {"elevation_deg", ae.elevationDeg},
                     {"score", r.score},
                     {"mean_gain_deg", r.meanGainDeg},
                     {"lit_vertices", r.lit}};
        if (r.light.index >= 0) {
            item["name"] = r.light.name;
            item["index"] = r.light.index;
        }
        list.push_back(item);
    }
    for (const auto& n : report->notes) std::cerr << "relume: note: " << n << std::endl;
    if (a.json) {
        printJson(list);
        return {};
    }
    std::printf("view \"%s\": %zu visible vertices, mean largest gap %.1f°\n",
                s->project().views[static_cast<std::size_t>(*view)].name.c_str(), report->result.visible,
                report->result.meanGapDeg);
    for (std::size_t i = 0; i < list.size(); ++i) {
        const auto& j = list[i];
        const auto lp = j["light_lp"];
        std::printf("%zu. azimuth %5.1f°, elevation %4.1f°  (lp %.3f %.3f %.3f)  score %.4f, expected gain %.2f° per visible vertex%s%s\n",
                    i + 1, j["azimuth_deg"].get<double>(), j["elevation_deg"].get<double>(), lp[0].get<double>(),
                    lp[1].get<double>(), lp[2].get<double>(), j["score"].get<double>(), j["mean_gain_deg"].get<double>(),
                    j.contains("name") ? ", candidate " : "", j.contains("name") ? j["name"].get<std::string>().c_str() : "");
    }
    return {};
}

}  // namespace

void addSuggestCommand(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto a = std::make_shared<SuggestArgs>();
    auto* c = app.add_subcommand(
        "suggest",
        "where to put the lamp next for a view: every visible vertex votes for the light that fills the middle\n"
        "of its largest angular gap, and the heaviest directions are scored by simulating each (its shadow\n"
        "map and the gain of every vertex it lights); with --candidates, the candidate directions are ranked\n"
        "(docs/method.md \"Next light\"). Samples of every view count. Changes nothing in the project.\n"
        "Examples:\n"
        "  relume suggest vase.relume --view front\n"
        "  relume suggest vase.relume --view front --candidates dome.lp --exclude-used --count 5 --json");
    c->add_option("project", a->project, "project folder")->required();
    c->add_option("--view", a->view, "view name or index")->required();
    c->add_option("--candidates", a->candidates, "an .lp file of reachable directions (lp frame of the view) to rank");
    c->add_flag("--exclude-used", a->excludeUsed, "with --candidates: leave out those within 1° of a photo's light");
    c->add_option("--count", a->count, "how many to print, best first (default 3)");
    c->add_option("--min-elevation", a->minElevation,
                  "the lowest elevation a lamp can reach in the view's frame, degrees above the plane facing the\n"
                  "camera (default 10 without --candidates: a hand-held lamp on the camera's side, above the table;\n"
                  "none with them); directions below it are moved up to it, candidates below it left out")
        ->check(CLI::Range(0.0, 89.0));
    c->add_option("--measure", a->measure,
                  "how a candidate's new samples are scored against each vertex's existing ones: coverage (default\n"
                  "without --candidates; how much nearer it brings the directions that light each vertex to a light it\n"
                  "has, over the lamp's reach, weighted by the vertex's share of the image; scored on the CPU), light\n"
                  "(default with --candidates; the angle to the nearest light that gave the vertex a kept sample, the\n"
                  "mean over the vertices it lights; on the GPU with --device gpu) or reflection (METHOD.md and the\n"
                  "paper: the distance in θ = ∠(R, E), summed); docs/method.md \"Next light\"")
        ->check(CLI::IsMember({"coverage", "light", "reflection"}));
    c->add_flag("--json", a->json, "machine-readable: a list, best first (docs/json.md \"JSON output\")");
    c->callback([a, &g, &code] { code = runCommand([&] { return runSuggest(*a, g); }); });
}

}  // namespace relume::cli
