#pragma once
// The per-vertex reflectance models (docs/method.md "Reflectance models"). Every model is linear in its
// coefficients: per vertex and colour channel, f = Σ_j c_j φ_j, with basis functions φ_j of the
// light in the vertex's local frame (tangent, bitangent, normal: model/tangent_frame.h) and of the
// view (x = R·E with R = 2 (N·L) N − L, E the unit vector from the surface to the camera centre).
// One mechanism fits them all: per-vertex normal equations Σ φφᵀ, Σ φ y (samples/normal_equations.h).
//
//   cubic        1, x, x², x³                                  (the paper's model; 12 floats)
//   cos-cubic    max(N·L, 0) · (1, x, x², x³)                  (12 floats)
//   ptm          1, u, v, u², uv, v²  (u, v: the light's tangent-plane coordinates; 18 floats)
//   hsh1         hemispherical harmonics of order 1, 4 terms   (12 floats)
//   hsh2         hemispherical harmonics of order 2, 9 terms   (27 floats)
//   hsh1-spec    hsh1 + specular lobes max(x, 0)^8, ^32, ^128  (view dependent; 21 floats)
//   lum-hsh3     one luminance function: HSH order 3 (16 terms) + the three lobes, times a
//                colour (3 floats): 22 floats
//   learned      9 light functions learned from the project's own samples, tabulated on an
//                octahedral grid in the local frame (model/learned_basis.h; 27 floats)
//
// Per-channel models store channel c's coefficients at [c·K, c·K + K) (K terms); the luminance
// model stores its K luminance coefficients, then the three channel gains. A fit domain says
// what f predicts: linear RGB, or sRGB-encoded values (decoded after evaluation).
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/learned_basis.h"

namespace relume::model {

enum class ReflectanceModel { Cubic, CosCubic, Ptm, Hsh1, Hsh2, Hsh1Spec, LumHsh3, Learned };
enum class FitDomain { Linear, Srgb };

constexpr int kMaxBasis = 19;          // terms of the largest basis (lum-hsh3)
constexpr int kMaxCoefficients = 27;   // floats per vertex of the largest models (hsh2, learned)
using Coefficients = std::array<float, kMaxCoefficients>;

// What the basis functions read of one sample or one rendered pixel.
struct BasisInput {
    float u = 0, v = 0, w = 1;  // the light in the local frame (model/tangent_frame.h)
    float x = 0;                // R·E
    float nl = 1;               // N·L with the shading normal (the cosine weight)
};

struct ModelInfo {
    ReflectanceModel model;
    std::string_view name;
    int terms;            // K, basis functions per channel (or of the luminance)
    bool luminance;       // one luminance function times a colour, instead of one per channel
    bool cosineWeighted;  // every basis function carries max(N·L, 0) (a shadow keeps the rest)
    bool viewDependent;   // reads x = R·E
    // Fitted on every sample the camera sees, shadowed or not, and rendered without shadow tests:
    // the basis models shadowing itself (RTI models). The polynomial models are fitted on lit
    // samples only and rendered with shadow maps, as the paper does.
    bool fitsShadows;
    // Nested fallbacks: the number of leading terms of each lower model, smallest first, ending
    // with `terms`. A vertex whose samples do not determine the full basis is fitted on a prefix.
    std::vector<int> levels;
    // Index of the first specular lobe term (terms when none): lobes are seen by few samples
    // (lights near the mirror direction), so the fit damps them harder (FitOptions::lobeRidge).
    int firstLobe;
    std::string_view formula;  // for exports and --help
    // The basis is learned per project (model/learned_basis.h) and travels with the fit.
    bool learnedBasis = false;
    int floats() const { return luminance ? terms + 3 : 3 * terms; }
};

const ModelInfo& modelInfo(ReflectanceModel m);
const std::vector<ReflectanceModel>& allModels();
std::string_view modelName(ReflectanceModel m);
std::optional<ReflectanceModel> parseModel(std::string_view name);
std::string modelNameList();  // "cubic, cos-cubic, ..." for messages

// The names of the model's stored coefficients, in storage order, as exports write them:
// relume_r0..relume_b3 for the polynomial models (stable since the first release), else
// relume_<model>_<channel><j> (model name with '_' for '-'), and for the luminance model
// relume_<model>_y<j> then relume_<model>_kr, _kg, _kb.
std::vector<std::string> coefficientNames(ReflectanceModel m);
// The paper's family: a cubic in x = R·E (possibly cosine-weighted), which the moments hold.
inline bool isPolynomial(ReflectanceModel m) {
    return m == ReflectanceModel::Cubic || m == ReflectanceModel::CosCubic;
}
// Whether the model reads the light in the tangent frame (exports then write the tangent).
inline bool usesTangentFrame(ReflectanceModel m) { return !isPolynomial(m); }

std::string_view domainName(FitDomain d);  // "linear" | "srgb"
std::optional<FitDomain> parseDomain(std::string_view name);

// The K basis values φ_j. With `unshadowed`, cosine-weighted models leave out their weight (what
// a pixel in cast shadow is scaled from). `learned` is the learned model's basis (zeros without).
void evaluateBasis(ReflectanceModel m, const BasisInput& in, float* phi, bool unshadowed = false,
                   const LearnedBasis* learned = nullptr);

// The model's value in its fit domain (not clamped), given the basis values.
std::array<float, 3> combine(ReflectanceModel m, const Coefficients& c, const float* phi);

// Linear RGB: the model evaluated, clamped to [0, 1] and decoded from its domain, then times
// `scale` (ambient light in a shadow; scale ≤ 1).
std::array<float, 3> evaluateLinear(ReflectanceModel m, FitDomain d, const Coefficients& c,
                                    const BasisInput& in, bool unshadowed = false, float scale = 1.0f,
                                    const LearnedBasis* learned = nullptr);

// The paper's cubic (used by the moments fit and its tests).
inline float evalCubic(const float* c, float x) { return c[0] + x * (c[1] + x * (c[2] + x * c[3])); }

}  // namespace relume::model
