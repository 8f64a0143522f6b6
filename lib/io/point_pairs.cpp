#include "io/point_pairs.h"

#include <cmath>
#include <string>

#include "io/atomic_file.h"

namespace relume::io {
using nlohmann::json;

namespace {

std::string pairName(std::size_t i) { return "pair " + std::to_string(i + 1) + ": "; }

// A fixed-size array of finite numbers, or nullopt.
template <int N>
std::optional<Eigen::Matrix<double, N, 1>> numbers(const json& j) {
    if (!j.is_array() || j.size() != N) return std::nullopt;
    Eigen::Matrix<double, N, 1> v;
    for (int k = 0; k < N; ++k) {
        if (!j[k].is_number()) return std::nullopt;
        v[k] = j[k].get<double>();
        if (!std::isfinite(v[k])) return std::nullopt;
    }
    return v;
}

Expected<PointPairEntry> entryFromJson(const json& j, std::size_t i) {
    if (!j.is_object()) return fail(pairName(i) + "must be an object with \"image\" and \"mesh\" or \"vertex\"");
    PointPairEntry e;
    if (!j.contains("image")) return fail(pairName(i) + "missing \"image\" (the pixel [x, y])");
    const auto image = numbers<2>(j["image"]);
    if (!image) return fail(pairName(i) + "\"image\" must be two numbers (pixel x, y)");
    e.image = *image;
    const bool hasMesh = j.contains("mesh"), hasVertex = j.contains("vertex");
    if (hasMesh && hasVertex) return fail(pairName(i) + "give either \"mesh\" or \"vertex\", not both");
    if (!hasMesh && !hasVertex)
        return fail(pairName(i) + "missing \"mesh\" (a world point [X, Y, Z]) or \"vertex\" (an index)");
    if (hasMesh) {
        const auto mesh = numbers<3>(j["mesh"]);
        if (!mesh) return fail(pairName(i) + "\"mesh\" must be three numbers (world X, Y, Z)");
        e.mesh = *mesh;
    } else {
        const auto& v = j["vertex"];
        if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<long long>() < 0))
            return fail(pairName(i) + "\"vertex\" must be a vertex index (an integer from 0)");
        e.vertex = v.get<std::size_t>();
    }
    return e;
}

}  // namespace

Expected<PointPairsFile> pointPairsFromJson(const json& j) {
    if (!j.is_object()) return fail("a point pairs file must be a JSON object with \"pairs\"");
    if (!j.contains("pairs") || !j["pairs"].is_array())
        return fail("\"pairs\" must be an array of {\"image\": [x, y], \"mesh\": [X, Y, Z] or \"vertex\": i}");
    PointPairsFile file;
    for (std::size_t i = 0; i < j["pairs"].size(); ++i) {
        auto e = entryFromJson(j["pairs"][i], i);
        if (!e) return std::unexpected(e.error());
        file.pairs.push_back(*e);
    }
    if (j.contains("focal_px") && !j["focal_px"].is_null()) {
        const auto& f = j["focal_px"];
        if (!f.is_number() || !std::isfinite(f.get<double>()) || f.get<double>() <= 0)
            return fail("\"focal_px\" must be a positive number (the focal length in pixels) or be left out");
        file.focalPx = f.get<double>();
    }
    return file;
}

json pointPairsToJson(const PointPairsFile& file) {
    json pairs = json::array();
    for (const auto& e : file.pairs) {
        json p = {{"image", {e.image.x(), e.image.y()}}};
        if (e.mesh) p["mesh"] = {e.mesh->x(), e.mesh->y(), e.mesh->z()};
        if (e.vertex) p["vertex"] = *e.vertex;
        pairs.push_back(std::move(p));
    }
    json j = {{"pairs", std::move(pairs)}};
    if (file.focalPx) j["focal_px"] = *file.focalPx;
    return j;
}

Expected<PointPairsFile> readPointPairs(const std::filesystem::path& path) {
    auto text = readFile(path);
    if (!text) return std::unexpected(text.error());
    const json j = json::parse(*text, nullptr, false);
    if (j.is_discarded()) return fail(path.string() + ": not valid JSON");
    return withContext(pointPairsFromJson(j), path.string() + ": ");
}

Status writePointPairs(const std::filesystem::path& path, const PointPairsFile& file) {
    const json j = pointPairsToJson(file);
    // Round trip through the reader so a bad entry (both or neither of mesh/vertex, NaN) is
    // refused here rather than when the file is read back.
    if (auto check = pointPairsFromJson(j); !check)
        return failWithContext(check.error(), "not writing " + path.string() + ": ");
    return writeFileAtomic(path, j.dump(2) + "\n");
}

Expected<std::vector<Eigen::Vector3d>> meshPoints(const PointPairsFile& file, const model::Mesh& mesh) {
    std::vector<Eigen::Vector3d> points;
    points.reserve(file.pairs.size());
    for (std::size_t i = 0; i < file.pairs.size(); ++i) {
        const auto& e = file.pairs[i];
        if (e.mesh) {
            points.push_back(*e.mesh);
        } else if (e.vertex && *e.vertex < mesh.vertexCount()) {
            points.push_back(mesh.positions[*e.vertex].cast<double>());
        } else if (e.vertex) {
            return fail(pairName(i) + "vertex " + std::to_string(*e.vertex) + " does not exist: the mesh has " +
                        std::to_string(mesh.vertexCount()) +
                        " vertices (indices from 0); were the pairs picked on another mesh?");
        } else {
            return fail(pairName(i) + "has neither a mesh point nor a vertex");
        }
    }
    return points;
}

}  // namespace relume::io
