#include "io/ply_export.h"

#include <cstring>

#include "io/atomic_file.h"
#include "model/tangent_frame.h"

namespace relume::io {

namespace {
template <class T>
void put(std::string& out, T value) {
    static_assert(std::endian::native == std::endian::little, "PLY writer assumes a little-endian host");
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    out.append(bytes, sizeof(T));
}
}  // namespace

namespace {

// Binary little-endian PLY: positions, normals, the model's properties when given, faces.
Status writePly(const std::filesystem::path& path, const model::Mesh& mesh, const PlyModel* d) {
    const std::size_t n = mesh.vertexCount();
    if (mesh.normals.size() != n) return fail("internal: the mesh has no normal per vertex");
    if (d && (d->coefficients.size() != n || d->state.size() != n || d->samples.size() != n))
        return fail("internal: PLY export arrays do not match the mesh's vertex count");
    const bool basis = d && model::modelInfo(d->model).learnedBasis;
    if (basis && !(d->learned && d->learned->valid() && d->learned->terms == model::modelInfo(d->model).terms))
        return fail("internal: a learned model is exported without its basis");
    std::string out;
    out += "ply\nformat binary_little_endian 1.0\n";
    if (d) {
        const auto& info = model::modelInfo(d->model);
        out += "comment relume model " + std::string(info.name) + "\n";
        out += "comment relume domain " + std::string(model::domainName(d->domain)) + "\n";
        out += "comment relume formula " + std::string(info.formula) + "\n";
        if (model::isPolynomial(d->model))
            out += "comment relume coefficients c0..c3 of the polynomial in x = R.E per channel, " +
                   std::string(d->domain == model::FitDomain::Linear ? "linear RGB" : "sRGB values") + "\n";
        out += "comment relume state 0 unobserved, 1 under-determined, 2 fitted\n";
        if (basis) out += "comment relume basis_grid " + std::to_string(d->learned->grid) + "\n";
        for (const auto& c : d->comments) out += "comment relume " + c + "\n";
    }
    out += "element vertex " + std::to_string(n) + "\n";
    for (const char* p : {"x", "y", "z", "nx", "ny", "nz"}) out += std::string("property float ") + p + "\n";
    const bool tangents = d && model::usesTangentFrame(d->model);
    const int floats = d ? model::modelInfo(d->model).floats() : 0;
    if (d) {
        if (tangents)
            for (const char* p : {"tx", "ty", "tz", "relume_frame_nx", "relume_frame_ny", "relume_frame_nz"})
                out += std::string("property float ") + p + "\n";
        for (const auto& name : model::coefficientNames(d->model)) out += "property float " + name + "\n";
        out += "property uchar relume_state\nproperty ushort relume_samples\nproperty ushort relume_borrowed\n";
    }
    out += "element face " + std::to_string(mesh.triangles.size()) + "\n";
    out += "property list uchar int vertex_indices\n";
    const std::size_t nodes = basis ? static_cast<std::size_t>(d->learned->grid) * d->learned->grid : 0;
    if (basis) {
        out += "element relume_basis " + std::to_string(nodes) + "\n";
        for (int k = 0; k < d->learned->terms; ++k) out += "property float relume_basis_p" + std::to_string(k) + "\n";
    }
    out += "end_header\n";
    out.reserve(out.size() + n * (6 * 4 + (d ? (floats + 3) * 4 + 5 : 0)) + mesh.triangles.size() * 13);
    for (std::size_t v = 0; v < n; ++v) {
        for (int k = 0; k < 3; ++k) put(out, mesh.positions[v][k]);
        for (int k = 0; k < 3; ++k) put(out, mesh.normals[v][k]);
        if (!d) continue;
        if (tangents) {
            const auto& frameNormal = mesh.frameNormal(v);
            const auto t = model::tangentFrame(frameNormal).t;
            for (int k = 0; k < 3; ++k) put(out, t[k]);
            for (int k = 0; k < 3; ++k) put(out, frameNormal[k]);
        }
        for (int k = 0; k < floats; ++k) put(out, d->coefficients[v][k]);
        put(out, d->state[v]);
        put(out, d->samples[v]);
        put(out, d->borrowed && !d->borrowed->empty() ? (*d->borrowed)[v] : std::uint16_t{0});
    }
    for (const auto& t : mesh.triangles) {
        put(out, static_cast<std::uint8_t>(3));
        for (auto i : t) put(out, static_cast<std::int32_t>(i));
    }
    for (std::size_t node = 0; node < nodes; ++node)
        for (int k = 0; k < d->learned->terms; ++k) put(out, d->learned->values[k * nodes + node]);
    return writeFileAtomic(path, out);
}

}  // namespace

Status writeModelPly(const std::filesystem::path& path, const PlyModel& d) { return writePly(path, d.mesh, &d); }

Status writeMeshPly(const std::filesystem::path& path, const model::Mesh& mesh) {
    return writePly(path, mesh, nullptr);
}

}  // namespace relume::io
