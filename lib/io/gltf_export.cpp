#include "io/gltf_export.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <limits>
#include <sstream>

#include "io/atomic_file.h"
#include "model/tangent_frame.h"

namespace relume::io {

namespace {

// The model's one buffer, each attribute a tightly packed view of it (4-byte aligned: glTF's rule).
class GltfBuilder {
public:
    explicit GltfBuilder(tinygltf::Model& model) : m_model(model) { m_model.buffers.emplace_back(); }

    // `components` floats per vertex; returns the accessor's index.
    int addFloats(const std::vector<float>& values, int components, int type, int target) {
        const std::size_t count = values.size() / static_cast<std::size_t>(components);
        const int view = addView(values.data(), values.size() * sizeof(float), target);
        tinygltf::Accessor a;
        a.bufferView = view;
        a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
        a.count = count;
        a.type = type;
        m_model.accessors.push_back(a);
        return static_cast<int>(m_model.accessors.size() - 1);
    }
    int addIndices(const std::vector<std::uint32_t>& indices) {
        const int view = addView(indices.data(), indices.size() * sizeof(std::uint32_t), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
        tinygltf::Accessor a;
        a.bufferView = view;
        a.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
        a.count = indices.size();
        a.type = TINYGLTF_TYPE_SCALAR;
        m_model.accessors.push_back(a);
        return static_cast<int>(m_model.accessors.size() - 1);
    }
    tinygltf::Accessor& accessor(int i) { return m_model.accessors[static_cast<std::size_t>(i)]; }

private:
    int addView(const void* data, std::size_t bytes, int target) {
        auto& buffer = m_model.buffers.front().data;
        tinygltf::BufferView v;
        v.buffer = 0;
        v.byteOffset = buffer.size();
        v.byteLength = bytes;
        v.target = target;
        buffer.resize(buffer.size() + bytes);
        std::memcpy(buffer.data() + v.byteOffset, data, bytes);
        m_model.bufferViews.push_back(v);
        return static_cast<int>(m_model.bufferViews.size() - 1);
    }
    tinygltf::Model& m_model;
};

tinygltf::Value stringValue(std::string_view s) { return tinygltf::Value(std::string(s)); }

}  // namespace

Status writeModelGltf(const std::filesystem::path& path, const PlyModel& d) {
    const model::Mesh& mesh = d.mesh;
    const std::size_t n = mesh.vertexCount();
    if (mesh.normals.size() != n) return fail("internal: the mesh has no normal per vertex");
    if (d.coefficients.size() != n || d.state.size() != n || d.samples.size() != n)
        return fail("internal: glTF export arrays do not match the mesh's vertex count");
    if (n == 0) return fail("the mesh has no vertices to export");
    const auto& info = model::modelInfo(d.model);
    const int floats = info.floats();
    const bool tangents = model::usesTangentFrame(d.model);

    std::vector<float> positions, normals, colours, tangent, frame, state, samples, borrowed;
    const int packs = (floats + 3) / 4;
    std::vector<std::vector<float>> coefficients(static_cast<std::size_t>(packs), std::vector<float>(4 * n, 0.0f));
    positions.reserve(3 * n);
    normals.reserve(3 * n);
    colours.reserve(3 * n);
    Eigen::Vector3f lo = Eigen::Vector3f::Constant(std::numeric_limits<float>::max()), hi = -lo;
    for (std::size_t v = 0; v < n; ++v) {
        const Eigen::Vector3f& p = mesh.positions[v];
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
        positions.insert(positions.end(), {p.x(), p.y(), p.z()});
        // glTF wants unit normals; a degenerate one points up rather than nowhere.
        Eigen::Vector3f normal = mesh.normals[v];
        normal = normal.squaredNorm() > 0 ? normal.normalized() : Eigen::Vector3f::UnitZ();
        normals.insert(normals.end(), {normal.x(), normal.y(), normal.z()});
        // The preview: light and eye along the frame's normal (u = v = 0, w = 1, x = R·E = 1).
        const auto rgb =
            model::evaluateLinear(d.model, d.domain, d.coefficients[v], {0, 0, 1, 1, 1}, false, 1.0f, d.learned);
        colours.insert(colours.end(), {rgb[0], rgb[1], rgb[2]});
        for (int k = 0; k < floats; ++k) coefficients[static_cast<std::size_t>(k / 4)][4 * v + k % 4] = d.coefficients[v][k];
        if (tangents) {
            const auto& f = mesh.frameNormal(v);
            const auto t = model::tangentFrame(f).t;
            tangent.insert(tangent.end(), {t[0], t[1], t[2]});
            frame.insert(frame.end(), {f[0], f[1], f[2]});
        }
        state.push_back(d.state[v]);
        samples.push_back(d.samples[v]);
        borrowed.push_back(d.borrowed && !d.borrowed->empty() ? (*d.borrowed)[v] : 0.0f);
    }
    std::vector<std::uint32_t> indices;
    indices.reserve(3 * mesh.triangles.size());
    for (const auto& t : mesh.triangles) indices.insert(indices.end(), {t[0], t[1], t[2]});

    tinygltf::Model out;
    out.asset.version = "2.0";
    out.asset.generator = "Relume";
    GltfBuilder b(out);
    tinygltf::Primitive primitive;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    const int position = b.addFloats(positions, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    b.accessor(position).minValues = {lo.x(), lo.y(), lo.z()};  // required for POSITION
    b.accessor(position).maxValues = {hi.x(), hi.y(), hi.z()};
    primitive.attributes["POSITION"] = position;
    primitive.attributes["NORMAL"] = b.addFloats(normals, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["COLOR_0"] = b.addFloats(colours, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    for (int k = 0; k < packs; ++k)
        primitive.attributes["_RELUME_COEFFS_" + std::to_string(k)] =
            b.addFloats(coefficients[static_cast<std::size_t>(k)], 4, TINYGLTF_TYPE_VEC4, TINYGLTF_TARGET_ARRAY_BUFFER);
    if (tangents) {
        primitive.attributes["_RELUME_TANGENT"] = b.addFloats(tangent, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
        primitive.attributes["_RELUME_FRAME_NORMAL"] = b.addFloats(frame, 3, TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    primitive.attributes["_RELUME_STATE"] = b.addFloats(state, 1, TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["_RELUME_SAMPLES"] = b.addFloats(samples, 1, TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.attributes["_RELUME_BORROWED"] = b.addFloats(borrowed, 1, TINYGLTF_TYPE_SCALAR, TINYGLTF_TARGET_ARRAY_BUFFER);
    primitive.indices = b.addIndices(indices);

    tinygltf::Mesh gltfMesh;
    gltfMesh.name = "relume-model";
    gltfMesh.primitives.push_back(primitive);
    out.meshes.push_back(gltfMesh);
    tinygltf::Node node;
    node.mesh = 0;
    out.nodes.push_back(node);
    tinygltf::Scene scene;
    scene.nodes.push_back(0);
    out.scenes.push_back(scene);
    out.defaultScene = 0;

    tinygltf::Value::Array names;
    for (const auto& name : model::coefficientNames(d.model)) names.push_back(stringValue(name));
    tinygltf::Value::Array comments;
    for (const auto& c : d.comments) comments.push_back(stringValue(c));
    tinygltf::Value::Object relume{
        {"model", stringValue(info.name)},
        {"domain", stringValue(model::domainName(d.domain))},
        {"formula", stringValue(info.formula)},
        {"coefficients", tinygltf::Value(names)},
        {"state", stringValue("0 unobserved, 1 under-determined, 2 fitted")},
        {"preview", stringValue("COLOR_0: the model lit and seen along the frame normal, linear RGB")},
        {"comments", tinygltf::Value(comments)},
        {"format_version", tinygltf::Value(1)}};
    if (info.learnedBasis) {
        if (!d.learned || !d.learned->valid() || d.learned->terms != info.terms)
            return fail("internal: a learned model is exported without its basis");
        tinygltf::Value::Array values;
        for (const float x : d.learned->values) values.push_back(tinygltf::Value(static_cast<double>(x)));
        relume["basis"] = tinygltf::Value(tinygltf::Value::Object{{"grid", tinygltf::Value(d.learned->grid)},
                                                                  {"terms", tinygltf::Value(d.learned->terms)},
                                                                  {"values", tinygltf::Value(values)}});
    }
    out.asset.extras = tinygltf::Value(tinygltf::Value::Object{{"relume", tinygltf::Value(relume)}});

    std::string extension = path.extension().string();
    std::transform(extension.begin(), extension.end(), extension.begin(), [](unsigned char c) { return std::tolower(c); });
    const bool binary = extension == ".glb";
    std::ostringstream stream;
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToStream(&out, stream, !binary, binary))
        return fail("could not encode the glTF for " + path.string());
    return writeFileAtomic(path, stream.str());
}

}  // namespace relume::io
