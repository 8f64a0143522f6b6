#include "cli_json.h"

#include "io/project_file.h"
#include "model/light.h"

namespace relume::cli {
using nlohmann::json;

json meshJson(const pipeline::Session& s) {
    const auto& r = s.meshReport();
    return {{"file", s.project().meshFile},
            {"vertices", s.mesh().vertexCount()},
            {"faces", s.mesh().triangles.size()},
            {"normals_from_file", r.normalsFromFile},
            {"degenerate_faces", r.degenerateFaces},
            {"unreferenced_vertices", r.unreferencedVertices},
            {"notes", r.notes()}};
}

json cameraJson(const model::Camera& c) {
    json R = json::array();
    for (int r = 0; r < 3; ++r) R.push_back({c.R(r, 0), c.R(r, 1), c.R(r, 2)});
    const Eigen::Vector3d C = c.center();
    return {{"width", c.width}, {"height", c.height}, {"fx", c.fx},  {"fy", c.fy},
            {"cx", c.cx},       {"cy", c.cy},         {"dist", c.dist}, {"R", R},
            {"t", {c.t[0], c.t[1], c.t[2]}},          {"centre", {C[0], C[1], C[2]}}};
}

json projectInfoJson(const pipeline::Session& s) {
    const auto& p = s.project();
    json views = json::array();
    for (std::size_t i = 0; i < p.views.size(); ++i) {
        const auto& c = p.views[i].camera;
        views.push_back({{"index", i},
                         {"name", p.views[i].name},
                         {"width", c.width},
                         {"height", c.height},
                         {"camera_source", p.views[i].cameraSource},
                         {"color", p.views[i].color ? io::colorCorrectionToJson(*p.views[i].color) : json(nullptr)}});
    }
    json photos = json::array();
    for (const auto& ph : p.photos) {
        json item = {{"id", ph.id},
                     {"file", ph.originalName},
                     {"path", ph.file},
                     {"view", ph.view},
                     {"role", model::roleName(ph.role)},
                     {"status", model::statusName(ph.status)},
                     {"message", ph.message},
                     {"file_present", std::filesystem::is_regular_file(s.folder() / ph.file)},
                     {"bytes", ph.sha256.empty() ? json(nullptr) : json(ph.bytes)},
                     {"sha256", ph.sha256.empty() ? json(nullptr) : json(ph.sha256)},
                     {"light_world", nullptr}};
        addLightFields(item, p, ph);
        photos.push_back(item);
    }
    return {{"name", p.name},
            {"schema", p.schemaVersion},
            {"mesh", meshJson(s)},
            {"views", views},
            {"photos", photos},
            {"settings", io::settingsToJson(p.settings)}};
}

void addLightFields(json& item, const model::Project& project, const model::Photo& photo) {
    item["light_lp"] = item["light_world"] = item["azimuth_deg"] = item["elevation_deg"] = nullptr;
    if (!photo.lightLp) return;
    const Eigen::Vector3d& lp = *photo.lightLp;
    const Eigen::Vector3d world = *model::worldLight(project, photo);
    const auto ae = model::azimuthElevation(lp);
    item["light_lp"] = {lp.x(), lp.y(), lp.z()};
    item["light_world"] = {world.x(), world.y(), world.z()};
    item["azimuth_deg"] = ae.azimuthDeg;
    item["elevation_deg"] = ae.elevationDeg;
}

json fitSummaryJson(const pipeline::FitSummary& f, model::ReflectanceModel m, std::size_t vertices) {
    json counts = json::array();
    for (const auto& c : f.sampleCounts)
        counts.push_back({{"photo", c.photo},
                          {"facing", c.counts.facing},
                          {"visible", c.counts.visible},
                          {"in_image", c.counts.inImage},
                          {"lit", c.counts.lit},
                          {"saturated", c.counts.saturated},
                          {"beyond_range", c.counts.beyondRange},
                          {"kept", c.counts.kept}});
    return {{"model", std::string(model::modelName(m))},
            {"sample_counts", counts},
            {"vertices", vertices},
            {"photos_used", f.photosUsed},
            {"photos_projected", f.photosProjected},
            {"photos_projected_gpu", f.photosProjectedGpu},
            {"photos_from_cache", f.photosFromCache},
            {"photos_failed", f.photosFailed},
            {"photos_unaligned", f.photosUnaligned},
            {"notes", f.notes},
            {"samples", f.samples},
            {"fitted", f.fitted},
            {"under_determined", f.underDetermined},
            {"unobserved", f.unobserved},
            {"sample_store_bytes", f.sampleStoreBytes},
            {"device", f.device},
            {"propagation",
             {{"enabled", f.propagation.enabled},
              {"receivers", f.propagation.receivers},
              {"samples", f.propagation.samples},
              {"iterations", f.propagation.iterations},
              {"converged", f.propagation.converged},
              {"fitted_without", f.propagation.fittedWithout},
              {"fitted_with", f.propagation.fittedWith}}}};
}

json validationJson(const pipeline::ValidationReport& r) {
    json photos = json::array();
    for (const auto& c : r.photos)
        photos.push_back({{"photo", c.photo},
                          {"file", c.file},
                          {"psnr_srgb", c.psnrSrgb},
                          {"psnr_linear", c.psnrLinear},
                          {"rmse", c.rmseLinear},
                          {"rmse_srgb", c.rmseSrgb},
                          {"pixels", c.pixels},
                          {"error_map", c.errorMap.empty() ? json(nullptr) : json(c.errorMap.string())}});
    return {{"photos", photos},
            {"mean_psnr_srgb", r.meanPsnrSrgb},
            {"mean_psnr_linear", r.meanPsnrLinear},
            {"mean_rmse", r.meanRmseLinear},
            {"mean_rmse_srgb", r.meanRmseSrgb},
            {"notes", r.notes}};
}

json coverageJson(const std::vector<pipeline::ViewCoverage>& views) {
    json out = json::array();
    for (const auto& c : views)
        out.push_back({{"view", c.view},
                       {"visible", c.visible},
                       {"fitted", c.fitted},
                       {"under_determined", c.underDetermined},
                       {"unobserved", c.unobserved},
                       {"median_gap_deg", c.medianGapDeg},
                       {"p90_gap_deg", c.p90GapDeg},
                       {"max_gap_deg", c.maxGapDeg},
                       {"enough", c.enough},
                       {"verdict", c.verdict}});
    return out;
}

}  // namespace relume::cli
