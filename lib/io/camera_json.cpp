#include "io/camera_json.h"

#include <Eigen/LU>  // determinant
#include <cmath>

#include "io/atomic_file.h"

namespace relume::io {
using nlohmann::json;

namespace {
Expected<double> number(const json& j, const char* key) {
    if (!j.contains(key)) return fail(std::string("missing \"") + key + "\"");
    if (!j[key].is_number()) return fail(std::string("\"") + key + "\" must be a number");
    const double v = j[key].get<double>();
    if (!std::isfinite(v)) return fail(std::string("\"") + key + "\" is not finite");
    return v;
}
}  // namespace

Expected<model::Camera> cameraFromJson(const json& j) {
    if (!j.is_object()) return fail("a camera must be a JSON object");
    model::Camera c;
    double* fields[] = {&c.fx, &c.fy, &c.cx, &c.cy};
    const char* names[] = {"fx", "fy", "cx", "cy"};
    for (int i = 0; i < 4; ++i) {
        auto v = number(j, names[i]);
        if (!v) return std::unexpected(v.error());
        *fields[i] = *v;
    }
    auto w = number(j, "width");
    auto h = number(j, "height");
    if (!w) return std::unexpected(w.error());
    if (!h) return std::unexpected(h.error());
    if (*w < 1 || *h < 1 || *w != std::floor(*w) || *h != std::floor(*h))
        return fail("\"width\" and \"height\" must be positive integers");
    c.width = static_cast<int>(*w);
    c.height = static_cast<int>(*h);
    if (c.fx <= 0 || c.fy <= 0) return fail("\"fx\" and \"fy\" must be positive");
    if (j.contains("dist")) {
        const auto& d = j["dist"];
        if (!d.is_array() || d.size() > 5) return fail("\"dist\" must be an array of up to 5 numbers");
        for (std::size_t i = 0; i < d.size(); ++i) {
            if (!d[i].is_number()) return fail("\"dist\" must hold numbers");
            c.dist[i] = d[i].get<double>();
        }
    }
    if (!j.contains("R") || !j["R"].is_array() || j["R"].size() != 3)
        return fail("\"R\" must be a 3×3 array of rows (world → camera)");
    for (int r = 0; r < 3; ++r) {
        const auto& row = j["R"][r];
        if (!row.is_array() || row.size() != 3) return fail("\"R\" must be a 3×3 array of rows");
        for (int k = 0; k < 3; ++k) {
            if (!row[k].is_number()) return fail("\"R\" must hold numbers");
            c.R(r, k) = row[k].get<double>();
        }
    }
    if (!c.R.allFinite()) return fail("\"R\" is not finite");
    const double orthoError = (c.R * c.R.transpose() - Eigen::Matrix3d::Identity()).norm();
    if (orthoError > 1e-3 || c.R.determinant() < 0)
        return fail("\"R\" is not a rotation (orthonormal with determinant +1)");
    if (!j.contains("t") || !j["t"].is_array() || j["t"].size() != 3)
        return fail("\"t\" must be an array of 3 numbers");
    for (int k = 0; k < 3; ++k) {
        if (!j["t"][k].is_number()) return fail("\"t\" must hold numbers");
        c.t[k] = j["t"][k].get<double>();
    }
    if (!c.t.allFinite()) return fail("\"t\" is not finite");
    return c;
}

json cameraToJson(const model::Camera& c) {
    json R = json::array();
    for (int r = 0; r < 3; ++r) R.push_back({c.R(r, 0), c.R(r, 1), c.R(r, 2)});
    return {{"width", c.width}, {"height", c.height}, {"fx", c.fx}, {"fy", c.fy},
            {"cx", c.cx},       {"cy", c.cy},         {"dist", c.dist}, {"R", R},
            {"t", {c.t[0], c.t[1], c.t[2]}}};
}

Expected<model::Camera> readCameraFile(const std::filesystem::path& path) {
    auto text = readFile(path);
    if (!text) return std::unexpected(text.error());
    json j = json::parse(*text, nullptr, false);
    if (j.is_discarded()) return fail(path.string() + ": not valid JSON");
    return withContext(cameraFromJson(j), path.string() + ": ");
}

Status writeCameraFile(const std::filesystem::path& path, const model::Camera& c) {
    return writeFileAtomic(path, cameraToJson(c).dump(2) + "\n");
}

}  // namespace relume::io
