#include "synth/materials.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/tangent_frame.h"
#include "samples/sample_store.h"

namespace relume::synth {

namespace {
// Position scaled to [-1, 1] over the mesh's bounding box.
std::vector<Eigen::Vector3f> normalisedPositions(const model::Mesh& mesh) {
    const auto b = model::bounds(mesh);
    const Eigen::Vector3f half = ((b.max - b.min) * 0.5f).cwiseMax(Eigen::Vector3f::Constant(1e-12f));
    std::vector<Eigen::Vector3f> out;
    out.reserve(mesh.positions.size());
    for (const auto& p : mesh.positions) out.push_back((p - b.center()).cwiseQuotient(half));
    return out;
}
}  // namespace

CoefficientMaterial::CoefficientMaterial(model::ReflectanceModel m, const model::Mesh& mesh, Field field)
    : m_model(m), m_field(std::move(field)) {
    m_coefficients.reserve(mesh.positions.size());
    for (const auto& p : mesh.positions) m_coefficients.push_back(m_field(p));
}

CoefficientMaterial CoefficientMaterial::smooth(const model::Mesh& mesh, model::ReflectanceModel m) {
    const auto b = model::bounds(mesh);
    const Eigen::Vector3f center = b.center();
    const Eigen::Vector3f half = ((b.max - b.min) * 0.5f).cwiseMax(Eigen::Vector3f::Constant(1e-12f));
    Field field = [center, half](const Eigen::Vector3f& p) {
        const Eigen::Vector3f q = (p - center).cwiseQuotient(half);
        model::Coefficients c{};
        for (int ch = 0; ch < 3; ++ch) {
            const float phase = 2.1f * ch;
            const float u = std::sin(1.3f * q.x() + phase), w = std::cos(1.1f * q.y() - phase);
            const float d = std::sin(0.9f * q.z() + 0.5f * phase);
            c[ch * 4 + 0] = 0.47f + 0.08f * u;   // 0.39..0.55
            c[ch * 4 + 1] = 0.15f * w;           // |c1| ≤ 0.15
            c[ch * 4 + 2] = 0.10f * d;           // |c2| ≤ 0.10
            c[ch * 4 + 3] = 0.08f * u * w;       // |c3| ≤ 0.08  → f ∈ [0.06, 0.88]
        }
        return c;
    };
    return CoefficientMaterial(m, mesh, std::move(field));
}

Eigen::Vector3f CoefficientMaterial::shade(const ShadingPoint& s) const {
    // A light never reaches a surface that faces away from it (attached shadow), whatever the model.
    const float nl = s.n.dot(s.l);
    if (nl <= 0) return Eigen::Vector3f::Zero();
    model::Coefficients c{};
    if (m_field) {
        c = m_field(s.p);
    } else {
        for (int k = 0; k < 3; ++k)
            for (int i = 0; i < model::kMaxCoefficients; ++i)
                c[i] += s.bary[k] * m_coefficients[(*s.triangle)[k]][i];
    }
    const Eigen::Vector3f l = model::tangentFrame(s.n).local(s.l);
    float phi[model::kMaxBasis];
    model::evaluateBasis(m_model, {l.x(), l.y(), l.z(), samples::reflectedDotEye(s.n, s.l, s.e), nl}, phi);
    const auto rgb = model::combine(m_model, c, phi);
    return {rgb[0], rgb[1], rgb[2]};
}

LambertGgxMaterial LambertGgxMaterial::procedural(const model::Mesh& mesh) {
    // A few pigments in patches: a pattern a conservator would recognise as "painted".
    const Eigen::Vector3f palette[4] = {{0.62f, 0.18f, 0.12f},   // red ochre
                                        {0.75f, 0.62f, 0.35f},   // yellow ochre
                                        {0.15f, 0.30f, 0.55f},   // blue
                                        {0.70f, 0.70f, 0.66f}};  // off-white
    std::vector<Vertex> v;
    v.reserve(mesh.positions.size());
    for (const auto& q : normalisedPositions(mesh)) {
        const float u = std::sin(4.0f * q.x() + 1.7f * q.y()) + std::cos(3.0f * q.y() - 2.3f * q.z());
        const float w = 0.5f + 0.5f * std::sin(6.0f * q.x() * q.y() + 2.0f * q.z());
        const int patch = std::clamp(static_cast<int>((u + 2.0f) / 4.0f * 4.0f), 0, 3);
        const int next = (patch + 1) % 4;
        const Eigen::Vector3f albedo = palette[patch] * (1.0f - 0.3f * w) + palette[next] * (0.3f * w);
        const float roughness = 0.15f + 0.45f * (0.5f + 0.5f * std::sin(5.0f * q.z() + 2.0f * q.x()));
        v.push_back({albedo, roughness});
    }
    return LambertGgxMaterial(std::move(v));
}

Eigen::Vector3f LambertGgxMaterial::shade(const ShadingPoint& s) const {
    const float nl = s.n.dot(s.l), nv = s.n.dot(s.e);
    if (nl <= 0 || nv <= 0) return Eigen::Vector3f::Zero();
    Eigen::Vector3f albedo = Eigen::Vector3f::Zero();
    float roughness = 0;
    for (int k = 0; k < 3; ++k) {
        const auto& vx = m_vertices[(*s.triangle)[k]];
        albedo += s.bary[k] * vx.albedo;
        roughness += s.bary[k] * vx.roughness;
    }
    const Eigen::Vector3f h = (s.l + s.e).normalized();
    const float nh = std::max(s.n.dot(h), 0.0f), vh = std::max(s.e.dot(h), 0.0f);
    const float a = roughness * roughness, a2 = a * a;
    const float denom = nh * nh * (a2 - 1.0f) + 1.0f;
    const float D = a2 / (std::numbers::pi_v<float> * denom * denom);
    const float k = a * 0.5f;
    const float G = (nl / (nl * (1 - k) + k)) * (nv / (nv * (1 - k) + k));
    const float F = m_f0 + (1.0f - m_f0) * std::pow(1.0f - vh, 5.0f);
    const float specular = D * G * F / (4.0f * nl * nv);
    // Radiance = irradiance · BRDF · N·L with irradiance π · intensity (so white Lambert = intensity).
    return m_intensity * nl * (albedo + Eigen::Vector3f::Constant(std::numbers::pi_v<float> * specular));
}

}  // namespace relume::synth
