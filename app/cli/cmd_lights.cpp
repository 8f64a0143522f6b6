// Calibration commands: sphere (the outlines of a view's chrome spheres) and lights (the light of
// every photo from them, by hand, or through .lp files).
#include <iomanip>
#include <sstream>

#include "calib/sphere_outline.h"
#include "cli_common.h"
#include "cli_json.h"
#include "io/project_file.h"
#include "model/light.h"
#include "pipeline/session.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct SphereArgs {
    std::string project, view;
    int photo = 0;
    std::vector<std::string> circles, rim;
    bool ellipse = false, json = false;
};

struct LightsArgs {
    std::string project, view, exportLp, importLp;
    std::vector<std::string> set;
    bool all = false, json = false;
};

Expected<Eigen::Vector2d> parsePoint(const std::string& text, const std::string& option) {
    std::istringstream in(text);
    Eigen::Vector2d p;
    char comma = 0;
    if (!(in >> p.x() >> comma >> p.y()) || comma != ',' || !(in >> std::ws).eof() || !p.allFinite())
        return fail(option + ": expected X,Y, got \"" + text + "\"");
    return p;
}

Status runSphere(const SphereArgs& a, const GlobalOptions& g) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    auto view = s->resolveView(a.view);
    if (!view) return std::unexpected(view.error());
    std::vector<model::SphereOutline> spheres;
    if (!a.circles.empty() || !a.rim.empty()) {
        for (const auto& c : a.circles) {
            auto v = parseVector3(c, "--circle");
            if (!v) return std::unexpected(v.error());
            if (!(v->z() > 0)) return fail("--circle: the radius must be positive");
            spheres.push_back(model::SphereOutline::circle({v->x(), v->y()}, v->z()));
        }
        if (!a.rim.empty()) {
            std::vector<Eigen::Vector2d> points;
            for (const auto& r : a.rim) {
                auto p = parsePoint(r, "--rim");
                if (!p) return std::unexpected(p.error());
                points.push_back(*p);
            }
            auto fitted = calib::fitOutline(points, a.ellipse);
            if (!fitted) return failWithContext(fitted.error(), "--rim: ");
            spheres.push_back(*fitted);
        }
        if (auto st = s->setSpheres(*view, spheres); !st) return st;
    } else {
        auto found = s->findSpheres(*view, a.photo > 0 ? std::optional<int>(a.photo) : std::nullopt);
        if (!found) return std::unexpected(found.error());
        spheres = *found;
    }
    if (a.json) {
        json list = json::array();
        for (const auto& o : spheres) list.push_back(io::sphereToJson(o));
        printJson({{"view", s->project().views[*view].name}, {"spheres", list}});
        return {};
    }
    std::cout << std::fixed << std::setprecision(2);
    for (std::size_t i = 0; i < spheres.size(); ++i) {
        const auto& o = spheres[i];
        std::cout << "sphere " << i + 1 << ": centre " << o.center.x() << "," << o.center.y() << " radius " << o.radius;
        if (o.isEllipse) std::cout << " (ellipse " << o.a << "×" << o.b << ", " << o.angle * 180 / M_PI << "°)";
        if (o.rimPoints > 0) std::cout << ", rim fit " << o.rimResidual << " px RMS over " << o.rimPoints << " points";
        std::cout << "\n";
    }
    return {};
}

json photoLightJson(const pipeline::Session& s, const model::Photo& p) {
    json item = {{"photo", p.id},
                 {"file", p.originalName},
                 {"source", model::lightSourceName(p.lightSource)},
                 {"status", p.lightLp ? model::lightStatusName(p.lightStatus) : "failed"},
                 {"confidence", p.lightLp ? p.lightConfidence : 0.0},
                 {"message", p.lightMessage}};
    addLightFields(item, s.project(), p);
    return item;
}

Status runLights(const LightsArgs& a, const GlobalOptions& g) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    auto selected = selectViews(*s, a.view);
    if (!selected) return std::unexpected(selected.error());
    const std::vector<int>& views = *selected;
    const bool editing = !a.set.empty() || !a.importLp.empty() || !a.exportLp.empty();
    if ((!a.importLp.empty() || !a.exportLp.empty()) && a.view.empty())
        return fail("--import-lp and --export-lp need --view: an .lp file holds the lights of one view");
    if (auto st = s->checkOutput(a.exportLp, "--export-lp"); !st) return st;
    std::vector<std::string> notes;
    // Every --set checked before the first is stored: all or nothing.
    std::vector<std::pair<int, Eigen::Vector3d>> sets;
    for (const auto& item : a.set) {
        const auto eq = item.find('=');
        if (eq == std::string::npos) return fail("--set: expected PHOTO=X,Y,Z, got \"" + item + "\"");
        int id = 0;
        try {
            id = std::stoi(item.substr(0, eq));
        } catch (...) {
            return fail("--set: \"" + item.substr(0, eq) + "\" is not a photo id");
        }
        auto l = parseVector3(item.substr(eq + 1), "--set");
        if (!l) return std::unexpected(l.error());
        auto d = model::normalizedDirection(*l);
        if (!d) return failWithContext(d.error(), "--set " + item + ": ");
        if (!s->project().findPhoto(id)) return fail("--set: no photo " + std::to_string(id));
        sets.emplace_back(id, *d);
    }
    // Everything this command changes is one change: one journal entry, undone as one.
    auto changed = s->inOneEntry("lights", "lights of " + std::to_string(views.size()) + " view(s)", {{"all", a.all}},
                                 [&]() -> Status {
        for (const auto& [id, light] : sets)
            if (auto st = s->setLight(id, light); !st) return st;
        if (!a.importLp.empty()) {
            auto r = s->importLp(views.front(), a.importLp);
            if (!r) return std::unexpected(r.error());
            notes = r->notes;
        }
        if (!editing)
            for (int v : views) {
                auto d = s->detectLights(v, a.all, makeJob(g));
                if (!d) return std::unexpected(d.error());
            }
        return {};
    });
    if (!changed) return changed;
    if (!a.exportLp.empty())
        if (auto st = s->exportLp(views.front(), a.exportLp); !st) return st;
    json photos = json::array();
    for (const auto& p : s->project().photos)
        if (std::find(views.begin(), views.end(), p.view) != views.end()) photos.push_back(photoLightJson(*s, p));
    if (a.json) {
        printJson({{"photos", photos}, {"notes", notes}});
        return {};
    }
    for (const auto& n : notes) std::cout << "note: " << n << "\n";
    if (!a.exportLp.empty()) std::cout << "wrote " << a.exportLp << "\n";
    std::cout << std::fixed;
    for (const auto& p : photos) {
        std::cout << "photo " << p["photo"] << " " << p["file"].get<std::string>() << ": ";
        if (p["light_lp"].is_null()) {
            std::cout << "no light";
        } else {
            std::cout << std::setprecision(4) << "lp " << p["light_lp"][0].get<double>() << " " << p["light_lp"][1].get<double>()
                      << " " << p["light_lp"][2].get<double>() << std::setprecision(1) << " (az "
                      << p["azimuth_deg"].get<double>() << "°, el " << p["elevation_deg"].get<double>() << "°) "
                      << p["source"].get<std::string>() << ", " << p["status"].get<std::string>() << std::setprecision(2)
                      << ", confidence " << p["confidence"].get<double>();
        }
        if (!p["message"].get<std::string>().empty()) std::cout << " — " << p["message"].get<std::string>();
        std::cout << "\n";
    }
    return {};
}

}  // namespace

void addLightCommands(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto sa = std::make_shared<SphereArgs>();
    auto* cs = app.add_subcommand("sphere", "find or set the outline of the chrome sphere(s) of a view");
    cs->add_option("project", sa->project, "project folder")->required();
    cs->add_option("--view", sa->view, "view name or index")->required();
    cs->add_option("--photo", sa->photo, "find the sphere on this photo id (default: the view's first photo)");
    cs->add_option("--circle", sa->circles, "set an outline: CX,CY,R in pixels (repeat for several spheres)");
    cs->add_option("--rim", sa->rim, "set an outline from rim points X,Y (≥ 3; ≥ 5 with --ellipse)");
    cs->add_flag("--ellipse", sa->ellipse, "fit an ellipse to the --rim points");
    cs->add_flag("--json", sa->json, "machine-readable output");
    cs->callback([sa, &g, &code] { code = runCommand([&] { return runSphere(*sa, g); }); });

    auto la = std::make_shared<LightsArgs>();
    auto* cl = app.add_subcommand(
        "lights",
        "find each photo's light from the chrome sphere (photos whose light was not given), set lights by hand, "
        "or exchange them with .lp files");
    cl->add_option("project", la->project, "project folder")->required();
    cl->add_option("--view", la->view, "view name or index (default: every view)");
    cl->add_flag("--all", la->all, "re-detect every photo, also those whose light was given");
    cl->add_option("--set", la->set, "set a light by hand: PHOTO=X,Y,Z (view frame: x right, y up, z to camera)");
    cl->add_option("--export-lp", la->exportLp, "write the view's lights as an .lp file");
    cl->add_option("--import-lp", la->importLp, "take the view's lights from an .lp file (matched by file name)");
    cl->add_flag("--json", la->json, "machine-readable output");
    cl->callback([la, &g, &code] { code = runCommand([&] { return runLights(*la, g); }); });
}

}  // namespace relume::cli
