#include "model/reflectance.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "model/color.h"

namespace relume::model {

namespace {

const std::vector<ModelInfo>& table() {
    static const std::vector<ModelInfo> models = {
        {ReflectanceModel::Cubic, "cubic", 4, false, false, true, false, {1, 2, 3, 4}, 4,
         "c0 + c1 x + c2 x^2 + c3 x^3, x = R.E"},
        {ReflectanceModel::CosCubic, "cos-cubic", 4, false, true, true, false, {1, 2, 3, 4}, 4,
         "max(N.L, 0) (c0 + c1 x + c2 x^2 + c3 x^3), x = R.E"},
        {ReflectanceModel::Ptm, "ptm", 6, false, false, false, true, {1, 3, 6}, 6,
         "c0 + c1 u + c2 v + c3 u^2 + c4 u v + c5 v^2, (u, v, w) = (L.T, L.B, L.N)"},
        {ReflectanceModel::Hsh1, "hsh1", 4, false, false, false, true, {1, 4}, 4,
         "sum_j c_j H_j(L), H: hemispherical harmonics (Gautron 2004) of order 1 in the local frame"},
        {ReflectanceModel::Hsh2, "hsh2", 9, false, false, false, true, {1, 4, 9}, 9,
         "sum_j c_j H_j(L), H: hemispherical harmonics (Gautron 2004) of order 2 in the local frame"},
        {ReflectanceModel::Hsh1Spec, "hsh1-spec", 7, false, false, true, true, {1, 4, 7}, 4,
         "sum_j c_j H_j(L) (order 1) + c4 max(x,0)^8 + c5 max(x,0)^32 + c6 max(x,0)^128, x = R.E"},
        {ReflectanceModel::LumHsh3, "lum-hsh3", 19, true, false, true, true, {1, 4, 9, 16, 19}, 16,
         "(k_r, k_g, k_b) (sum_j c_j H_j(L) (order 3) + c16 max(x,0)^8 + c17 max(x,0)^32 + "
         "c18 max(x,0)^128)"},
        {ReflectanceModel::Learned, "learned", 9, false, false, false, true, {1, 4, 9}, 9,
         "sum_j c_j P_j(L), P_j: the project's j-th learned light function, bilinear on a G x G "
         "octahedral grid of the local light (s, t) = (a + b, a - b), (a, b) = (u, v) / (|u| + |v| + "
         "max(w, 0)); the grid is in the export",
         true},
    };
    return models;
}

// Hemispherical harmonics (Gautron et al. 2004): H_l^m = K_l^m P_l^|m|(2 cos θ − 1) times
// √2 cos(mφ) (m > 0), √2 sin(|m|φ) (m < 0) or 1. Written without angles: with t = 2w − 1,
// (1 − t²)^{m/2} cos(mφ) = 2^m q^m Re((u + iv)^m) for q = √(w / (1 + w)), so P_l^m is taken in
// its reduced form P_l^m / (1 − t²)^{m/2}, which has no square roots. Order l = 0..order, m = −l..l.
void hemisphericalHarmonics(int order, float u, float v, float w, float* out) {
    w = std::clamp(w, 0.0f, 1.0f);  // below the horizon: the horizon's values
    const double t = 2.0 * w - 1.0, q = std::sqrt(w / (1.0 + w));
    double re[4] = {1, 0, 0, 0}, im[4] = {0, 0, 0, 0}, qm[4] = {1, 0, 0, 0};
    for (int m = 1; m <= order; ++m) {  // (u + iv)^m and (2q)^m
        re[m] = re[m - 1] * u - im[m - 1] * v;
        im[m] = re[m - 1] * v + im[m - 1] * u;
        qm[m] = qm[m - 1] * 2.0 * q;
    }
    // Reduced associated Legendre P̄_l^m(t), l, m ≤ 3.
    double p[4][4] = {};
    double pmm = 1.0;
    for (int m = 0; m <= order; ++m) {
        if (m > 0) pmm *= -(2.0 * m - 1.0);
        p[m][m] = pmm;
        if (m + 1 <= order) p[m + 1][m] = t * (2.0 * m + 1.0) * pmm;
        for (int l = m + 2; l <= order; ++l)
            p[l][m] = ((2.0 * l - 1.0) * t * p[l - 1][m] - (l + m - 1.0) * p[l - 2][m]) / (l - m);
    }
    int j = 0;
    for (int l = 0; l <= order; ++l) {
        for (int m = -l; m <= l; ++m) {
            const int a = std::abs(m);
            double ratio = 1.0;  // (l − |m|)! / (l + |m|)!
            for (int k = l - a + 1; k <= l + a; ++k) ratio /= k;
            const double norm = std::sqrt((2.0 * l + 1.0) * ratio / (2.0 * std::numbers::pi));
            const double angular = m == 0 ? 1.0 : std::numbers::sqrt2 * (m > 0 ? re[a] : im[a]);
            out[j++] = static_cast<float>(norm * p[l][a] * qm[a] * angular);
        }
    }
}

void specularLobes(float x, float* out) {
    const float c = std::max(x, 0.0f);
    const float c2 = c * c, c4 = c2 * c2, c8 = c4 * c4, c16 = c8 * c8, c32 = c16 * c16;
    const float c64 = c32 * c32;
    out[0] = c8;
    out[1] = c32;
    out[2] = c64 * c64;
}

}  // namespace

const ModelInfo& modelInfo(ReflectanceModel m) { return table()[static_cast<std::size_t>(m)]; }

const std::vector<ReflectanceModel>& allModels() {
    static const std::vector<ReflectanceModel> all = [] {
        std::vector<ReflectanceModel> v;
        for (const auto& i : table()) v.push_back(i.model);
        return v;
    }();
    return all;
}

std::string_view modelName(ReflectanceModel m) { return modelInfo(m).name; }

std::optional<ReflectanceModel> parseModel(std::string_view name) {
    for (const auto& i : table())
        if (i.name == name) return i.model;
    return std::nullopt;
}

std::string modelNameList() {
    std::string s;
    for (const auto& i : table()) s += (s.empty() ? "" : ", ") + std::string(i.name);
    return s;
}

std::vector<std::string> coefficientNames(ReflectanceModel m) {
    const ModelInfo& info = modelInfo(m);
    std::vector<std::string> names;
    std::string prefix = "relume_";
    if (usesTangentFrame(m)) {
        std::string name(info.name);
        std::replace(name.begin(), name.end(), '-', '_');
        prefix += name + "_";
    }
    if (info.luminance) {
        for (int j = 0; j < info.terms; ++j) names.push_back(prefix + "y" + std::to_string(j));
        for (const char* k : {"kr", "kg", "kb"}) names.push_back(prefix + k);
        return names;
    }
    for (const char ch : {'r', 'g', 'b'})
        for (int j = 0; j < info.terms; ++j) names.push_back(prefix + ch + std::to_string(j));
    return names;
}

std::string_view domainName(FitDomain d) { return d == FitDomain::Linear ? "linear" : "srgb"; }

std::optional<FitDomain> parseDomain(std::string_view name) {
    if (name == "linear") return FitDomain::Linear;
    if (name == "srgb") return FitDomain::Srgb;
    return std::nullopt;
}

void evaluateBasis(ReflectanceModel m, const BasisInput& in, float* phi, bool unshadowed,
                   const LearnedBasis* learned) {
    switch (m) {
        case ReflectanceModel::Cubic:
        case ReflectanceModel::CosCubic: {
            const float w = m == ReflectanceModel::Cubic || unshadowed ? 1.0f : std::max(in.nl, 0.0f);
            phi[0] = w;
            phi[1] = w * in.x;
            phi[2] = phi[1] * in.x;
            phi[3] = phi[2] * in.x;
            return;
        }
        case ReflectanceModel::Ptm:
            phi[0] = 1.0f;
            phi[1] = in.u;
            phi[2] = in.v;
            phi[3] = in.u * in.u;
            phi[4] = in.u * in.v;
            phi[5] = in.v * in.v;
            return;
        case ReflectanceModel::Hsh1: hemisphericalHarmonics(1, in.u, in.v, in.w, phi); return;
        case ReflectanceModel::Hsh2: hemisphericalHarmonics(2, in.u, in.v, in.w, phi); return;
        case ReflectanceModel::Hsh1Spec:
            hemisphericalHarmonics(1, in.u, in.v, in.w, phi);
            specularLobes(in.x, phi + 4);
            return;
        case ReflectanceModel::LumHsh3:
            hemisphericalHarmonics(3, in.u, in.v, in.w, phi);
            specularLobes(in.x, phi + 16);
            return;
        case ReflectanceModel::Learned:
            if (learned && learned->terms == modelInfo(m).terms)
                learned->evaluate(in.u, in.v, in.w, phi);
            else
                std::fill(phi, phi + modelInfo(m).terms, 0.0f);
            return;
    }
}

std::array<float, 3> combine(ReflectanceModel m, const Coefficients& c, const float* phi) {
    const ModelInfo& info = modelInfo(m);
    const int k = info.terms;
    if (info.luminance) {
        float y = 0;
        for (int j = 0; j < k; ++j) y += c[j] * phi[j];
        return {c[k] * y, c[k + 1] * y, c[k + 2] * y};
    }
    std::array<float, 3> out{};
    for (int ch = 0; ch < 3; ++ch) {
        float acc = 0;
        for (int j = 0; j < k; ++j) acc += c[ch * k + j] * phi[j];
        out[ch] = acc;
    }
    return out;
}

std::array<float, 3> evaluateLinear(ReflectanceModel m, FitDomain d, const Coefficients& c,
                                    const BasisInput& in, bool unshadowed, float scale,
                                    const LearnedBasis* learned) {
    float phi[kMaxBasis];
    evaluateBasis(m, in, phi, unshadowed, learned);
    auto v = combine(m, c, phi);
    for (auto& x : v) {
        x = std::clamp(x, 0.0f, 1.0f);
        if (d == FitDomain::Srgb) x = srgbToLinear(x);
        x *= scale;
    }
    return v;
}

}  // namespace relume::model
