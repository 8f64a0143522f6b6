#include "io/project_file.h"

#include <algorithm>

#include "io/atomic_file.h"
#include "io/camera_json.h"
#include "model/light.h"

namespace relume::io {
using nlohmann::json;
namespace fs = std::filesystem;

json sphereToJson(const model::SphereOutline& o) {
    json j = {{"center", {o.center.x(), o.center.y()}}, {"radius", o.radius},
              {"rim_residual", o.rimResidual}, {"rim_points", o.rimPoints}, {"ellipse", nullptr}};
    if (o.isEllipse) j["ellipse"] = {{"a", o.a}, {"b", o.b}, {"angle", o.angle}};
    return j;
}

json colorCorrectionToJson(const model::ColorCorrection& c) {
    json matrix = json::array(), corners = json::array();
    for (int r = 0; r < 3; ++r) matrix.push_back({c.matrix(r, 0), c.matrix(r, 1), c.matrix(r, 2)});
    for (const auto& p : c.chartCorners) corners.push_back({p.x(), p.y()});
    return {{"model", model::colorModelName(c.model)},
            {"space", model::colorFitSpaceName(c.space)},
            {"matrix", matrix},
            {"offset", {c.offset.x(), c.offset.y(), c.offset.z()}},
            {"curve", model::toneCurveName(c.curve)},
            {"gamma", {c.gamma.x(), c.gamma.y(), c.gamma.z()}},
            {"chart_file", c.chartFile},
            {"chart_photo", c.chartPhoto},
            {"reference", c.reference},
            {"delta_e_before", c.deltaEBefore},
            {"delta_e_after", c.deltaEAfter},
            {"patches_used", c.patchesUsed},
            {"chart_corners", corners},
            {"mask_chart", c.maskChart}};
}

namespace {

// nlohmann's message without its "[json.exception.out_of_range.403] " prefix, which means nothing
// to a user: "key 'views' not found", "type must be number, but is string".
std::string jsonProblem(const json::exception& e) {
    std::string m = e.what();
    const auto close = m.find("] ");
    if (m.starts_with("[json.exception.") && close != std::string::npos) m = m.substr(close + 2);
    return m;
}


Expected<model::ColorCorrection> colorCorrectionFromJson(const json& j) {
    model::ColorCorrection c;
    try {
        auto m = model::parseColorModel(j.at("model").get<std::string>());
        auto space = model::parseColorFitSpace(j.value("space", "linear"));
        if (!m || !space) return fail("the colour correction names an unknown model or space");
        c.model = *m;
        c.space = *space;
        for (int r = 0; r < 3; ++r)
            for (int k = 0; k < 3; ++k) c.matrix(r, k) = j.at("matrix").at(r).at(k).get<float>();
        for (int k = 0; k < 3; ++k) c.offset[k] = j.at("offset").at(k).get<float>();
        auto curve = model::parseToneCurve(j.value("curve", "none"));
        if (!curve) return fail("the colour correction names an unknown tone curve");
        c.curve = *curve;
        if (j.contains("gamma"))
            for (int k = 0; k < 3; ++k) c.gamma[k] = j["gamma"].at(k).get<float>();
        c.chartFile = j.value("chart_file", "");
        c.chartPhoto = j.value("chart_photo", 0);
        c.reference = j.value("reference", "xrite");
        c.deltaEBefore = j.value("delta_e_before", 0.0);
        c.deltaEAfter = j.value("delta_e_after", 0.0);
        c.patchesUsed = j.value("patches_used", 0);
        const json corners = j.value("chart_corners", json::array());
        for (std::size_t k = 0; k < 4 && k < corners.size(); ++k)
            c.chartCorners[k] = Eigen::Vector2f(corners[k].at(0).get<float>(), corners[k].at(1).get<float>());
        c.maskChart = j.value("mask_chart", false);
    } catch (const json::exception& e) {
        return fail(std::string("the colour correction is malformed: ") + jsonProblem(e));
    }
    if (!c.matrix.allFinite() || !c.offset.allFinite() || !(c.gamma.minCoeff() > 0))
        return fail("the colour correction is not finite (or has a gamma that is not positive)");
    return c;
}

Expected<model::SphereOutline> sphereFromJson(const json& j) {
    try {
        auto o = model::SphereOutline::circle({j.at("center").at(0).get<double>(), j.at("center").at(1).get<double>()},
                                              j.at("radius").get<double>());
        o.rimResidual = j.value("rim_residual", 0.0);
        o.rimPoints = j.value("rim_points", 0);
        if (j.contains("ellipse") && !j["ellipse"].is_null()) {
            o.isEllipse = true;
            o.a = j["ellipse"].at("a").get<double>();
            o.b = j["ellipse"].at("b").get<double>();
            o.angle = j["ellipse"].at("angle").get<double>();
        }
        if (!(o.radius > 0) || !(o.a > 0) || !(o.b > 0) || !o.center.allFinite())
            return fail("a sphere outline needs a finite centre and positive radii");
        return o;
    } catch (const json::exception& e) {
        return fail(std::string("a sphere outline is malformed: ") + jsonProblem(e));
    }
}

// A path the manifest names (the mesh copy, a photo, a chart photo) must stay inside the project
// folder: relative, without "..", so that a manifest from elsewhere cannot make Relume read or
// remove files outside it.
Status checkInsideProject(const std::string& path, const std::string& what) {
    const fs::path p(path);
    bool up = false;
    for (const auto& part : p) up |= part == "..";
    if (path.empty() || p.is_absolute() || p.has_root_name() || up)
        return fail(what + " \"" + path + "\" is not a path inside the project folder");
    return {};
}

// The manifest's paths are inside the folder by their text (checkInsideProject); a symbolic link
// on the way (photos/ itself, or one photo) could still lead out of it, to a file of the machine
// the project was opened on. Each file that exists is resolved and must stay under the project's
// own resolved folder. A missing file is left to the commands that need it.
Status checkLinksStayInside(const fs::path& folder, const model::Project& p) {
    std::error_code ec;
    const fs::path root = fs::canonical(folder, ec);
    if (ec) return {};  // the caller already read the manifest in it; nothing to compare against
    const auto check = [&](const std::string& file, const std::string& what) -> Status {
        const fs::path resolved = fs::weakly_canonical(root / file, ec);
        if (ec) return {};
        const auto [end, _] = std::mismatch(root.begin(), root.end(), resolved.begin(), resolved.end());
        if (end != root.end())
            return fail(what + " \"" + file + "\" is a link to " + resolved.string() +
                        ", outside the project folder; Relume reads only files inside it (copy the file in instead)");
        return {};
    };
    if (auto st = check(p.meshFile, "the mesh file"); !st) return st;
    for (const auto& photo : p.photos)
        if (auto st = check(photo.file, "photo " + std::to_string(photo.id) + ": its file"); !st) return st;
    for (const auto& view : p.views)
        if (view.color && !view.color->chartFile.empty())
            if (auto st = check(view.color->chartFile, "view \"" + view.name + "\": the chart photo"); !st) return st;
    return {};
}

Expected<std::optional<Eigen::Vector3d>> directionFromJson(const json& j, const char* key, int photo) {
    if (!j.contains(key) || j[key].is_null()) return std::optional<Eigen::Vector3d>();
    const auto& l = j[key];
    auto dir = model::normalizedDirection(
        Eigen::Vector3d(l.at(0).get<double>(), l.at(1).get<double>(), l.at(2).get<double>()));
    if (!dir) return failWithContext(dir.error(), "photo " + std::to_string(photo) + ": " + key + ": ");
    return std::optional<Eigen::Vector3d>(*dir);
}

// views: the project's views so far (a schema-1 light is read in its view's frame).
Expected<model::Photo> photoFromJson(const json& j, int schema, const std::vector<model::View>& views) {
    model::Photo p;
    try {
        p.id = j.at("id").get<int>();
        p.file = j.at("file").get<std::string>();
        p.originalName = j.value("original", fs::path(p.file).filename().string());
        p.view = j.at("view").get<int>();
        p.bytes = j.value("bytes", std::uint64_t(0));
        p.sha256 = j.value("sha256", "");
        if (p.id < 1) return fail("photo " + std::to_string(p.id) + ": photo ids are positive integers");
        if (!p.sha256.empty() && (p.sha256.size() != 64 || p.sha256.find_first_not_of("0123456789abcdef") != std::string::npos))
            return fail("photo " + std::to_string(p.id) + ": \"sha256\" is not a SHA-256 (64 lowercase hex digits)");
        if (auto st = checkInsideProject(p.file, "photo " + std::to_string(p.id) + ": its file"); !st)
            return std::unexpected(st.error());
        if (p.view < 0 || static_cast<std::size_t>(p.view) >= views.size())
            return fail("photo " + std::to_string(p.id) + " names view " + std::to_string(p.view) +
                        ", which does not exist");
        if (schema >= 2) {
            // "light" (world) is written for scripts only: the view-frame light is the record.
            auto lp = directionFromJson(j, "light_lp", p.id);
            if (!lp) return std::unexpected(lp.error());
            p.lightLp = *lp;
        } else {
            // Schema 1 kept world lights: read in the view's frame at the pose it has now (the pose
            // they were made with, unless the view was aligned after they were found).
            auto world = directionFromJson(j, "light", p.id);
            if (!world) return std::unexpected(world.error());
            if (*world) p.lightLp = model::worldToLp(**world, views[p.view].camera);
        }
        for (const auto& h : j.value("light_highlights", json::array())) {
            if (h.is_null()) p.highlights.emplace_back();
            else p.highlights.emplace_back(Eigen::Vector2d(h.at(0).get<double>(), h.at(1).get<double>()));
            if (p.highlights.back() && !p.highlights.back()->allFinite())
                return fail("photo " + std::to_string(p.id) + ": a highlight position is not finite");
        }
        auto source = model::parseLightSource(j.value("light_source", p.lightLp ? "manual" : "none"));
        auto lightStatus = model::parseLightStatus(j.value("light_status", "ok"));
        if (!source || !lightStatus) return fail("photo " + std::to_string(p.id) + ": unknown light source or status");
        p.lightSource = *source;
        p.lightStatus = *lightStatus;
        // A light that is "ok" from a source must be there: without it the photo would silently
        // wait (or, once projected, be fitted under a light nobody gave).
        if (p.lightSource != model::LightSource::None && p.lightStatus == model::LightStatus::Ok && !p.lightLp)
            return fail("photo " + std::to_string(p.id) + ": its light (from " + model::lightSourceName(p.lightSource) +
                        ") is marked ok but the manifest holds no direction (\"light_lp\")");
        p.lightConfidence = j.value("light_confidence", 1.0);
        p.lightMessage = j.value("light_message", "");
        auto role = model::parseRole(j.value("role", "fit"));
        auto status = model::parseStatus(j.value("status", "new"));
        if (!role) return fail("photo " + std::to_string(p.id) + ": unknown role");
        if (!status) return fail("photo " + std::to_string(p.id) + ": unknown status");
        p.role = *role;
        p.status = *status;
        p.message = j.value("message", "");
    } catch (const json::exception& e) {
        return fail(std::string("a photo entry is malformed: ") + jsonProblem(e));
    }
    return p;
}

}  // namespace

Expected<model::Project> projectFromJson(const json& j, bool readNewer) {
    if (!j.is_object() || j.value("format", "") != "relume-project")
        return fail("not a Relume project manifest (\"format\" is not \"relume-project\")");
    model::Project p;
    if (!j.contains("schema") || !j["schema"].is_number_integer())
        return fail("the manifest has no integer \"schema\"");
    p.schemaVersion = j["schema"].get<int>();
    if (p.schemaVersion > model::Project::kSchemaVersion && !readNewer)
        return fail(ErrorCode::NewerSchema, "the project was written by a newer Relume (schema " +
                    std::to_string(p.schemaVersion) + ", this version reads up to " +
                    std::to_string(model::Project::kSchemaVersion) + "); update Relume to open it");
    if (p.schemaVersion < 1) return fail("invalid schema version " + std::to_string(p.schemaVersion));
    try {
        p.name = j.value("name", "");
        p.meshFile = j.at("mesh").at("file").get<std::string>();
        if (auto st = checkInsideProject(p.meshFile, "the mesh file"); !st) return std::unexpected(st.error());
        p.meshOriginalName = j.at("mesh").value("original", "");
        for (const auto& v : j.at("views")) {
            model::View view;
            view.name = v.at("name").get<std::string>();
            if (auto problem = model::viewNameProblem(view.name))
                return fail("view \"" + view.name + "\": " + *problem + " (rename it in the manifest)");
            for (const auto& other : p.views)
                if (other.name == view.name) return fail("two views are named \"" + view.name + "\"");
            auto cam = cameraFromJson(v.at("camera"));
            if (!cam) return failWithContext(cam.error(), "view \"" + view.name + "\": ");
            view.camera = *cam;
            view.cameraSource = v.value("camera_source", "given");
            for (const auto& sj : v.value("spheres", json::array())) {
                auto sphere = sphereFromJson(sj);
                if (!sphere) return failWithContext(sphere.error(), "view \"" + view.name + "\": ");
                view.spheres.push_back(*sphere);
            }
            if (v.contains("color") && !v["color"].is_null()) {
                auto color = colorCorrectionFromJson(v["color"]);
                if (!color) return failWithContext(color.error(), "view \"" + view.name + "\": ");
                if (!color->chartFile.empty())
                    if (auto st = checkInsideProject(color->chartFile, "view \"" + view.name + "\": the chart photo"); !st)
                        return std::unexpected(st.error());
                view.color = *color;
            }
            p.views.push_back(view);
        }
        for (const auto& ph : j.at("photos")) {
            auto photo = photoFromJson(ph, p.schemaVersion, p.views);
            if (!photo) return std::unexpected(photo.error());
            for (const auto& other : p.photos)
                if (other.id == photo->id)
                    return fail("two photos have id " + std::to_string(photo->id) + " (" + other.file + " and " +
                                photo->file + "): ids must be unique");
            p.photos.push_back(*photo);
        }
        const json s = j.value("settings", json::object());
        auto model = model::parseModel(s.value("model", "cos-cubic"));
        if (!model) return fail("unknown reflectance model in settings");
        p.settings.model = *model;
        const std::string frame = s.value("basis_frame", "normal");
        if (frame != "normal" && frame != "view") return fail("unknown basis_frame in settings (normal or view)");
        p.settings.frame = frame == "view" ? model::BasisFrame::View : model::BasisFrame::Normal;
        auto domain = model::parseDomain(s.value("domain", "linear"));
        if (!domain) return fail("unknown fit domain in settings (linear or srgb)");
        p.settings.domain = *domain;
        if (s.contains("model_selection") && !s["model_selection"].is_null()) {
            const json& sel = s["model_selection"];
            model::ModelSelection selection;
            selection.folds = sel.at("folds").get<int>();
            selection.samples = sel.at("samples").get<std::size_t>();
            for (const auto& c : sel.at("scores")) {
                auto m = model::parseModel(c.at("model").get<std::string>());
                auto d = model::parseDomain(c.at("domain").get<std::string>());
                if (!m || !d) return fail("unknown model or domain in settings.model_selection");
                selection.scores.push_back({*m, *d, c.at("held_out_psnr_srgb").get<double>()});
            }
            p.settings.selection = std::move(selection);
        }
        p.settings.saturation = s.value("saturation", p.settings.saturation);
        p.settings.ambient = s.value("ambient", p.settings.ambient);
        p.settings.depthMapSize = s.value("depth_map_size", p.settings.depthMapSize);
        if (s.contains("propagation")) {
            const json& pr = s["propagation"];
            auto& o = p.settings.propagation;
            o.enabled = pr.value("enabled", o.enabled);
            o.minCoverage = pr.value("min_coverage", o.minCoverage);
            o.maxNormalAngleDeg = pr.value("max_normal_angle_deg", o.maxNormalAngleDeg);
            o.maxIterations = pr.value("max_iterations", o.maxIterations);
            if (!(o.minCoverage >= 0 && o.minCoverage <= 1) || !(o.maxNormalAngleDeg > 0 && o.maxNormalAngleDeg < 90) ||
                o.maxIterations < 0)
                return fail("settings.propagation out of range (min_coverage 0..1, max_normal_angle_deg 0..90, "
                            "max_iterations ≥ 0)");
        }
        p.nextPhotoId = j.value("next_photo_id", 1);
    } catch (const json::exception& e) {
        return fail(std::string("the manifest is malformed: ") + jsonProblem(e));
    }
    for (const auto& ph : p.photos) p.nextPhotoId = std::max(p.nextPhotoId, ph.id + 1);
    return p;
}

json projectToJson(const model::Project& p) {
    json views = json::array();
    for (const auto& v : p.views) {
        json spheres = json::array();
        for (const auto& o : v.spheres) spheres.push_back(sphereToJson(o));
        views.push_back({{"name", v.name},
                         {"camera", cameraToJson(v.camera)},
                         {"camera_source", v.cameraSource},
                         {"spheres", spheres},
                         {"color", v.color ? colorCorrectionToJson(*v.color) : json(nullptr)}});
    }
    json photos = json::array();
    for (const auto& ph : p.photos) {
        json light = nullptr, lightLp = nullptr, highlights = json::array();
        if (ph.lightLp) {
            lightLp = {ph.lightLp->x(), ph.lightLp->y(), ph.lightLp->z()};
            const Eigen::Vector3d world = *model::worldLight(p, ph);
            light = {world.x(), world.y(), world.z()};
        }
        for (const auto& h : ph.highlights) highlights.push_back(h ? json{h->x(), h->y()} : json(nullptr));
        json photo = {{"id", ph.id},
                      {"file", ph.file},
                      {"original", ph.originalName},
                      {"view", ph.view},
                      {"light_lp", lightLp},
                      {"light", light},
                      {"light_highlights", highlights},
                      {"light_source", model::lightSourceName(ph.lightSource)},
                      {"light_status", model::lightStatusName(ph.lightStatus)},
                      {"light_confidence", ph.lightConfidence},
                      {"light_message", ph.lightMessage},
                      {"role", model::roleName(ph.role)},
                      {"status", model::statusName(ph.status)},
                      {"message", ph.message}};
        if (!ph.sha256.empty()) {  // recorded at import (older projects have none until `check --repair`)
            photo["bytes"] = ph.bytes;
            photo["sha256"] = ph.sha256;
        }
        photos.push_back(std::move(photo));
    }
    return {{"format", "relume-project"},
            {"schema", model::Project::kSchemaVersion},
            {"name", p.name},
            {"mesh", {{"file", p.meshFile}, {"original", p.meshOriginalName}}},
            {"views", views},
            {"photos", photos},
            {"settings", settingsToJson(p.settings)},
            {"next_photo_id", p.nextPhotoId}};
}

json modelSelectionToJson(const model::ModelSelection& sel) {
    json scores = json::array();
    for (const auto& c : sel.scores)
        scores.push_back({{"model", std::string(model::modelName(c.model))},
                          {"domain", std::string(model::domainName(c.domain))},
                          {"held_out_psnr_srgb", c.heldOutPsnrSrgb}});
    return {{"folds", sel.folds}, {"samples", sel.samples}, {"scores", scores}};
}

json settingsToJson(const model::Settings& s) {
    return {{"model", std::string(model::modelName(s.model))},
            {"domain", std::string(model::domainName(s.domain))},
            {"basis_frame", s.frame == model::BasisFrame::View ? "view" : "normal"},
            {"model_selection", s.selection ? modelSelectionToJson(*s.selection) : json(nullptr)},
            {"saturation", s.saturation},
            {"ambient", s.ambient},
            {"depth_map_size", s.depthMapSize},
            {"propagation",
             {{"enabled", s.propagation.enabled},
              {"min_coverage", s.propagation.minCoverage},
              {"max_normal_angle_deg", s.propagation.maxNormalAngleDeg},
              {"max_iterations", s.propagation.maxIterations}}}};
}

Expected<model::Project> loadProject(const fs::path& folder, bool readNewer) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec))
        return fail(folder.string() + ": no such project folder (create one with `relume new`)");
    const fs::path manifest = folder / kManifestName;
    auto text = readFile(manifest);
    if (!text) return failWithContext(text.error(), folder.string() + " is not a Relume project: ");
    json j = json::parse(*text, nullptr, false);
    if (j.is_discarded()) return fail(manifest.string() + ": not valid JSON (corrupt or truncated)");
    auto project = withContext(projectFromJson(j, readNewer), manifest.string() + ": ");
    if (!project) return project;
    if (auto st = checkLinksStayInside(folder, *project); !st) return failWithContext(st.error(), manifest.string() + ": ");
    return project;
}

std::string manifestText(const model::Project& p) { return projectToJson(p).dump(2) + "\n"; }

Status saveProject(const fs::path& folder, const model::Project& p) {
    return writeFileAtomic(folder / kManifestName, manifestText(p));
}

fs::path cacheFolder(const fs::path& projectFolder) { return projectFolder / "cache"; }

namespace {

// The path as the file system will resolve it: absolute, symbolic links of its existing part
// followed, "." and ".." folded.
fs::path resolved(const fs::path& p) {
    std::error_code ec;
    fs::path r = fs::weakly_canonical(fs::absolute(p, ec), ec);
    return ec ? fs::absolute(p).lexically_normal() : r;
}

bool within(const fs::path& path, const fs::path& folder) {
    const fs::path rel = path.lexically_relative(folder);
    return !rel.empty() && *rel.begin() != "..";
}

// The project's own file or folder that `rel` (a path relative to the project folder) falls in,
// as words for the message; empty when it is none.
std::string ownPart(const fs::path& rel) {
    if (rel == ".") return "the project folder itself";
    const std::string first = rel.begin()->string();
    if (first == kManifestName || first.starts_with(std::string(".") + kManifestName)) return "its manifest";
    if (first == kLockName || first.starts_with(std::string(".") + kLockName)) return "its lock file";
    if (first == "journal.jsonl" || first == "journal.pending") return "its journal";
    for (const char* folder : {"mesh", "photos", "charts", "cache", "history", "trash"})
        if (first == folder) return std::string("its ") + folder + "/ folder";
    return "";
}

// Whether an existing file is a hard link to one of the project's own files.
bool hardLinkedIntoProject(const fs::path& output, const fs::path& project) {
    std::error_code ec;
    if (!fs::is_regular_file(output, ec) || fs::hard_link_count(output, ec) < 2 || ec) return false;
    for (auto it = fs::recursive_directory_iterator(project, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec)) {
        const fs::path rel = it->path().lexically_relative(project);
        if (!ownPart(rel).empty() && it->is_regular_file(ec) && fs::equivalent(it->path(), output, ec)) return true;
    }
    return false;
}

}  // namespace

Status checkOutputPath(const fs::path& projectFolder, const fs::path& output, const std::string& option,
                       const fs::path& allowed) {
    if (output.empty()) return {};
    const fs::path project = resolved(projectFolder);
    const fs::path out = resolved(output);
    const std::string refused = option + ": " + output.string() + " would write over ";
    const std::string where =
        "; write it outside the project's manifest, journal, mesh/, photos/, charts/, cache/, history/ and trash/";
    if (hardLinkedIntoProject(out, project)) return fail(refused + "a file of the project (a hard link to it)" + where);
    if (!within(out, project) && out != project) return {};
    // The command's own folder, as long as it really lies in the cache (not, through a link placed
    // there, in photos/).
    const fs::path own = allowed.empty() ? fs::path() : resolved(allowed);
    if (!own.empty() && within(own, project / "cache") && (out == own || within(out, own))) return {};
    const std::string part = ownPart(out == project ? fs::path(".") : out.lexically_relative(project));
    if (part.empty()) return {};
    return fail(refused + part + " of " + projectFolder.string() + where);
}

Status checkDistinctOutputs(const std::vector<std::pair<std::string, fs::path>>& outputs) {
    for (std::size_t i = 0; i < outputs.size(); ++i)
        for (std::size_t k = i + 1; k < outputs.size(); ++k) {
            if (outputs[i].second.empty() || outputs[k].second.empty()) continue;
            if (resolved(outputs[i].second) == resolved(outputs[k].second))
                return fail(outputs[i].first + " and " + outputs[k].first + " name the same file, " +
                            outputs[k].second.string() + "; give each its own");
        }
    return {};
}

}  // namespace relume::io
