// `relume color`: colour calibration of a view from a ColorChecker Classic photo, or of a chart
// photo alone (docs/method.md "Colour calibration").
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "calib/color_chart.h"
#include "cli_common.h"
#include "cli_json.h"
#include "io/project_file.h"
#include "pipeline/session.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct ColorArgs {
    std::string project, view, chart, chartOnly, model = "channel", space = "linear", curve = "none",
                reference = "xrite", corners, maskChart, image;
    bool off = false, json = false;
};

json vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Expected<std::array<Eigen::Vector2d, 4>> parseCorners(const std::string& text) {
    std::vector<double> values;
    std::string item;
    for (std::size_t i = 0; i <= text.size(); ++i) {
        if (i == text.size() || text[i] == ',') {
            try {
                std::size_t used = 0;
                values.push_back(std::stod(item, &used));
                if (used != item.size()) throw std::invalid_argument(item);
            } catch (const std::exception&) {
                return fail("--corners: \"" + item + "\" is not a number; give X1,Y1,X2,Y2,X3,Y3,X4,Y4 in pixels");
            }
            item.clear();
        } else {
            item += text[i];
        }
    }
    if (values.size() != 8)
        return fail("--corners: " + std::to_string(values.size()) +
                    " numbers; give the four outer corners of the corner patches as X1,Y1,X2,Y2,X3,Y3,X4,Y4 in pixels");
    std::array<Eigen::Vector2d, 4> out;
    for (int k = 0; k < 4; ++k) out[k] = Eigen::Vector2d(values[2 * k], values[2 * k + 1]);
    return out;
}

Expected<pipeline::ColorRequest> colorRequest(const ColorArgs& a) {
    pipeline::ColorRequest r;
    r.model = *model::parseColorModel(a.model);
    r.space = *model::parseColorFitSpace(a.space);
    r.curve = *model::parseToneCurve(a.curve);
    r.reference = a.reference;
    if (!a.corners.empty()) {
        auto corners = parseCorners(a.corners);
        if (!corners) return std::unexpected(corners.error());
        r.corners = *corners;
    }
    if (!a.image.empty()) r.comparisonImage = fs::path(a.image);
    return r;
}

json reportJson(const pipeline::ColorReport& r, const ColorArgs& a) {
    const auto& c = r.fit.correction;
    json patches = json::array();
    for (int i = 0; i < calib::kChartPatches; ++i) {
        const auto& m = r.chart.patches[i];
        const auto& p = r.fit.patches[i];
        patches.push_back({{"patch", i + 1},
                           {"name", calib::patchName(i)},
                           {"used", p.used},
                           {"problem", m.problem},
                           {"center", {m.center.x(), m.center.y()}},
                           {"measured_linear", vec(p.measured)},
                           {"reference_linear", vec(p.reference)},
                           {"corrected_linear", vec(p.corrected)},
                           {"delta_e_before", p.deltaEBefore},
                           {"delta_e_after", p.deltaEAfter}});
    }
    json corners = json::array();
    for (const auto& k : r.chart.corners) corners.push_back({k.x(), k.y()});
    json j = io::colorCorrectionToJson(c);
    j["chart"] = r.chartPhoto.string();
    j["detection"] = r.chart.method;
    j["orientation"] = r.chart.orientation();
    j["orientation_margin"] = r.chart.orientationMargin;
    j["chart_corners"] = corners;
    j["neutral_gamma"] = vec(r.fit.neutralGamma);
    j["notes"] = r.fit.notes;
    j["image"] = a.image.empty() ? json(nullptr) : json(a.image);
    j["patches"] = patches;
    return j;
}

void printReport(const pipeline::ColorReport& r) {
    const auto& c = r.fit.correction;
    std::printf("chart: %s (%s), %s, %d of 24 patches used\n", r.chartPhoto.filename().string().c_str(),
                r.chart.method == "mcc" ? "detected" : "corners given", r.chart.orientation().c_str(), c.patchesUsed);
    std::printf("  #  patch                  ΔE00 before  after\n");
    for (int i = 0; i < calib::kChartPatches; ++i) {
        const auto& p = r.fit.patches[i];
        std::printf(" %2d  %-22s %11.2f %6.2f%s\n", i + 1, calib::patchName(i), p.deltaEBefore, p.deltaEAfter,
                    p.used ? "" : ("  not used: " + r.chart.patches[i].problem).c_str());
    }
    std::printf("%s correction (%s fit%s, reference %s): mean ΔE00 %.2f → %.2f\n", model::colorModelName(c.model),
                model::colorFitSpaceName(c.space), c.curve == model::ToneCurve::Gamma ? ", gamma curve" : "",
                c.reference.c_str(), c.deltaEBefore, c.deltaEAfter);
    for (const auto& n : r.fit.notes) std::printf("  note: %s\n", n.c_str());
}

// The chart photo named on the command line: a photo id, a project photo's file name (the
// view's own first), or a file.
void resolveChart(const pipeline::Session& s, int view, const std::string& text, pipeline::ViewColorRequest& request) {
    const bool digits = !text.empty() && text.find_first_not_of("0123456789") == std::string::npos;
    if (digits && !fs::exists(text)) {
        request.photoId = std::stoi(text);
        return;
    }
    for (bool ownView : {true, false})
        for (const auto& p : s.project().photos)
            if (p.originalName == text && (p.view == view) == ownView) {
                request.photoId = p.id;
                return;
            }
    request.file = fs::path(text);
}

Status runColor(const ColorArgs& a, const GlobalOptions& g) {
    auto request = colorRequest(a);
    if (!request) return std::unexpected(request.error());
    if (!a.chartOnly.empty()) {
        if (!a.project.empty() || !a.view.empty() || !a.chart.empty() || a.off)
            return fail("--chart-only measures a photo without a project: give no project, --view, --chart or --off");
        auto report = pipeline::calibrateFromChart(a.chartOnly, *request, makeJob(g));
        if (!report) return std::unexpected(report.error());
        if (a.json) printJson(reportJson(*report, a));
        else printReport(*report);
        return {};
    }
    if (a.project.empty() || a.view.empty())
        return fail("give the project and --view, with --chart PHOTO or --off (or --chart-only PHOTO without a project)");
    auto session = openSession(a.project, Access::Write, g);
    if (!session) return std::unexpected(session.error());
    if (auto st = session->checkOutput(a.image, "--image"); !st) return st;
    auto view = session->resolveView(a.view);
    if (!view) return std::unexpected(view.error());
    const std::string viewName = session->project().views[static_cast<std::size_t>(*view)].name;
    if (a.off) {
        if (!a.chart.empty()) return fail("--off removes the view's correction: give no --chart with it");
        const bool had = session->project().views[static_cast<std::size_t>(*view)].color.has_value();
        if (auto st = session->clearColor(*view); !st) return st;
        if (a.json) printJson({{"view", viewName}, {"removed", had}, {"color", nullptr}});
        else std::cout << (had ? "view \"" + viewName + "\": colour correction removed; its photos are used as they are\n"
                               : "view \"" + viewName + "\" had no colour correction\n");
        return {};
    }
    if (a.chart.empty()) return fail("give --chart PHOTO (a photo id, a photo of the view, or a file), or --off");
    pipeline::ViewColorRequest viewRequest;
    viewRequest.color = *request;
    resolveChart(*session, *view, a.chart, viewRequest);
    if (!a.maskChart.empty()) viewRequest.maskChart = a.maskChart == "on";
    auto report = session->calibrateColor(*view, viewRequest, makeJob(g));
    if (!report) {
        Error e = report.error();
        e.message += "; view \"" + viewName + "\" keeps its previous colours";
        return std::unexpected(e);
    }
    if (a.json) {
        json j = reportJson(*report, a);
        j["view"] = viewName;
        printJson(j);
    } else {
        printReport(*report);
        std::cout << "view \"" << viewName << "\": correction saved; its photos are re-projected at the next fit"
                  << (report->fit.correction.maskChart ? " (the chart is masked out of them)" : "") << "\n";
    }
    return {};
}

}  // namespace

void addColorCommand(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto a = std::make_shared<ColorArgs>();
    auto* c = app.add_subcommand(
        "color",
        "calibrate a view's colours from a photo of an X-Rite ColorChecker Classic (24 patches): the chart is\n"
        "found (or placed with --corners), its patches measured, and a correction fitted that maps them onto\n"
        "the chart's published values; it applies to every photo of the view before projection\n"
        "(docs/method.md \"Colour calibration\").\n"
        "Examples:\n"
        "  relume color vase.relume --view front --chart 3            (photo 3 of the project shows the chart)\n"
        "  relume color vase.relume --view front --chart chart.jpg --model matrix --image check.png\n"
        "  relume color vase.relume --view front --off\n"
        "  relume color --chart-only chart.jpg --json                 (measure a chart photo, no project)");
    c->add_option("project", a->project, "project folder");
    c->add_option("--view", a->view, "view name or index");
    c->add_option("--chart", a->chart, "the chart photo: a photo id or file name of the view, or a separate photo file\n"
                                       "of the view's camera (copied into the project)");
    c->add_option("--chart-only", a->chartOnly, "measure this chart photo and print the correction, without a project");
    c->add_flag("--off", a->off, "remove the view's colour correction");
    c->add_option("--model", a->model, "channel: gain and offset per channel (default, as the paper); matrix: 3×3 + offset")
        ->check(CLI::IsMember({"channel", "matrix"}));
    c->add_option("--space", a->space, "fit on linear values (default) or on CIE Lab (perceptual: dark patches count more)")
        ->check(CLI::IsMember({"linear", "lab"}));
    c->add_option("--curve", a->curve, "none (default; photos are sRGB or linear as their format says), or gamma:\n"
                                       "a power per channel fitted on the neutral patches, for photos that are not")
        ->check(CLI::IsMember({"none", "gamma"}));
    c->add_option("--reference", a->reference, "xrite (default; charts after Nov. 2014), babelcolor, or a CSV file of\n"
                                               "24 lines L,a,b (Lab D50, patch order as printed)");
    c->add_option("--corners", a->corners, "place the chart by hand: X1,Y1,...,X4,Y4, the outer corners of its four\n"
                                           "corner patches in pixels, in order around the chart (any start, either way)");
    c->add_option("--mask-chart", a->maskChart, "on: mask the chart out of the view's projections (default when the\n"
                                                "chart photo is one of the view's photos); off: the chart was removed")
        ->check(CLI::IsMember({"on", "off"}));
    c->add_option("--image", a->image, "write a before/after PNG of the chart with its patches marked");
    c->add_flag("--json", a->json, "machine-readable report (docs/json.md \"JSON output\")");
    c->callback([a, &g, &code] { code = runCommand([&] { return runColor(*a, g); }); });
}

}  // namespace relume::cli
