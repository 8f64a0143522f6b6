#include "io/mesh_io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>

namespace relume::io {
namespace fs = std::filesystem;
using OMesh = OpenMesh::TriMesh_ArrayKernelT<>;

std::vector<std::string> MeshReport::notes() const {
    std::vector<std::string> n;
    if (nonManifoldCopies)
        n.push_back(std::to_string(nonManifoldCopies) + " vertex copies made for non-manifold edges were folded back onto the file's vertices");
    if (!normalsFromFile) n.push_back("the mesh has no normals: computed area-weighted normals");
    if (degenerateFaces)
        n.push_back(std::to_string(degenerateFaces) + " degenerate (zero-area) faces");
    if (unreferencedVertices)
        n.push_back(std::to_string(unreferencedVertices) +
                    " vertices are on no face (they stay unobserved)");
    return n;
}

bool isSupportedMeshExtension(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == ".ply" || ext == ".obj" || ext == ".off" || ext == ".stl";
}

Expected<LoadedMesh> loadMesh(const fs::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    if (!fs::exists(path, ec)) return fail(name + ": file not found");
    if (!isSupportedMeshExtension(path))
        return fail(name + ": unsupported mesh format (use PLY, OBJ, OFF or STL)");
    const auto bytes = fs::file_size(path, ec);
    if (bytes == 0) return fail(name + ": the file is empty");
    // A header may claim more than the file holds (a hostile or truncated file): the reader would
    // reserve memory for it before reading a vertex. Every vertex takes at least 3 bytes (three
    // binary chars; "0 0 0\n" in ASCII).
    const auto declared = declaredVertexCount(path);
    if (declared && *declared > bytes / 3)
        return fail(name + ": the file declares " + std::to_string(*declared) + " vertices, more than its " +
                    std::to_string(bytes) + " bytes can hold (corrupt or truncated)");
    if (declared)
        if (auto bad = badObjFaceIndex(path, *declared); !bad.empty()) return fail(name + ": " + bad);

    OMesh om;
    om.request_vertex_normals();
    OpenMesh::IO::Options opt = OpenMesh::IO::Options::VertexNormal;
    // OpenMesh prints its own diagnostics on std::cerr; we report ours instead.
    omerr().disable();
    omout().disable();
    bool ok = false;
    try {
        ok = OpenMesh::IO::read_mesh(om, name, opt);
    } catch (const std::bad_alloc&) {
        omerr().enable();
        return fail(name + ": not enough memory to read the mesh (" +
                    (declared ? std::to_string(*declared) + " vertices declared" : std::string("its size")) + ")");
    }
    omerr().enable();
    if (!ok) return fail(name + ": cannot read the mesh (corrupt, truncated or not a mesh file)");
    if (om.n_vertices() == 0) return fail(name + ": the mesh has no vertices");
    if (om.n_faces() == 0)
        return fail(name + ": the mesh has no faces (a point cloud cannot be projected onto)");

    LoadedMesh out;
    auto& mesh = out.mesh;
    // OpenMesh adds a copy of a vertex for each face that would make an edge non-manifold. The
    // copies come after the file's vertices, at the same positions: fold them back, so that vertex
    // i of every output is vertex i of the user's file.
    const std::size_t fileVertices = std::min<std::size_t>(declaredVertexCount(path).value_or(om.n_vertices()),
                                                           om.n_vertices());
    std::vector<std::uint32_t> original(om.n_vertices());
    for (std::size_t i = 0; i < original.size(); ++i) original[i] = static_cast<std::uint32_t>(i);
    if (fileVertices < om.n_vertices()) {
        std::unordered_map<std::string, std::uint32_t> byPosition;
        auto key = [&](std::size_t i) {
            const auto p = om.point(OMesh::VertexHandle(static_cast<int>(i)));
            return std::string(reinterpret_cast<const char*>(p.data()), sizeof(float) * 3);
        };
        for (std::size_t i = 0; i < fileVertices; ++i) byPosition.emplace(key(i), static_cast<std::uint32_t>(i));
        for (std::size_t i = fileVertices; i < original.size(); ++i) {
            const auto it = byPosition.find(key(i));
            if (it != byPosition.end()) original[i] = it->second;
        }
        out.report.nonManifoldCopies = om.n_vertices() - fileVertices;
    }
    mesh.positions.reserve(fileVertices);
    for (auto vh : om.vertices()) {
        if (static_cast<std::size_t>(vh.idx()) >= fileVertices) break;
        const auto p = om.point(vh);
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
            return fail(name + ": vertex " + std::to_string(vh.idx()) +
                        " has a non-finite coordinate (NaN or infinity)");
        mesh.positions.emplace_back(p[0], p[1], p[2]);
    }
    std::vector<bool> referenced(fileVertices, false);
    mesh.triangles.reserve(om.n_faces());
    for (auto fh : om.faces()) {
        model::Triangle t{};
        int k = 0;
        for (auto vh : om.fv_range(fh)) {
            const std::uint32_t v = original[vh.idx()];
            if (k < 3) t[k] = v;
            if (v < fileVertices) referenced[v] = true;
            ++k;
        }
        if (k == 3 && (t[0] >= fileVertices || t[1] >= fileVertices || t[2] >= fileVertices)) continue;
        if (k != 3) continue;
        const auto& a = mesh.positions[t[0]];
        if ((mesh.positions[t[1]] - a).cross(mesh.positions[t[2]] - a).squaredNorm() == 0.0f)
            ++out.report.degenerateFaces;
        mesh.triangles.push_back(t);
    }
    out.report.unreferencedVertices =
        static_cast<std::size_t>(std::count(referenced.begin(), referenced.end(), false));

    out.report.normalsFromFile = opt.check(OpenMesh::IO::Options::VertexNormal);
    if (out.report.normalsFromFile) {
        mesh.normals.reserve(mesh.positions.size());
        for (auto vh : om.vertices()) {
            if (static_cast<std::size_t>(vh.idx()) >= fileVertices) break;
            const auto n = om.normal(vh);
            model::Vec3f v(n[0], n[1], n[2]);
            const float len = v.norm();
            if (!std::isfinite(len) || len == 0) {
                out.report.normalsFromFile = false;  // unusable normals: recompute all
                break;
            }
            mesh.normals.push_back(v / len);
        }
    }
    if (!out.report.normalsFromFile) model::computeAreaWeightedNormals(mesh);
    return out;
}

std::string badObjFaceIndex(const fs::path& path, std::size_t vertices) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext != ".obj") return {};
    std::ifstream in(path, std::ios::binary);
    std::string line;
    const long long n = static_cast<long long>(vertices);
    for (std::size_t number = 1; std::getline(in, line); ++number) {
        if (line.size() < 2 || line[0] != 'f' || (line[1] != ' ' && line[1] != '\t')) continue;
        std::istringstream ls(line.substr(2));
        std::string corner;
        while (ls >> corner) {
            long long index = 0;
            try {
                index = std::stoll(corner.substr(0, corner.find('/')));
            } catch (...) {
                return "line " + std::to_string(number) + ": \"" + corner + "\" is not a vertex index";
            }
            // OBJ counts from 1, or from the end with negative indices (-1 the last vertex so far;
            // checked against all vertices here, which is what a file that lists them first means).
            if (index == 0 || index > n || index < -n)
                return "line " + std::to_string(number) + ": face index " + std::to_string(index) +
                       " is out of range (the file has " + std::to_string(vertices) + " vertices: 1…" +
                       std::to_string(vertices) + ", or -1…-" + std::to_string(vertices) + " from the end)";
        }
    }
    return {};
}

std::optional<std::size_t> declaredVertexCount(const fs::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    std::ifstream in(path, std::ios::binary);
    std::string line;
    if (ext == ".ply") {
        while (std::getline(in, line) && line.rfind("end_header", 0) != 0) {
            std::istringstream ls(line);
            std::string a, b;
            std::size_t n = 0;
            if (ls >> a >> b >> n && a == "element" && b == "vertex") return n;
        }
        return std::nullopt;
    }
    if (ext == ".off") {
        // "OFF" (maybe with the counts on the same line), comments, then "V F E".
        while (std::getline(in, line)) {
            const auto hash = line.find('#');
            if (hash != std::string::npos) line.resize(hash);
            std::istringstream ls(line);
            std::string first;
            if (!(ls >> first)) continue;
            if (first.find("OFF") != std::string::npos && !(ls >> first)) continue;
            try {
                return static_cast<std::size_t>(std::stoull(first));
            } catch (...) {
                return std::nullopt;
            }
        }
        return std::nullopt;
    }
    if (ext == ".obj") {
        std::size_t n = 0;
        while (std::getline(in, line)) n += line.size() > 2 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t');
        return n;
    }
    return std::nullopt;  // STL has no shared vertices: OpenMesh's merge is the definition
}

}  // namespace relume::io
