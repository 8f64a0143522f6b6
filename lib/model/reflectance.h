#pragma once
// The per-vertex reflectance models. Both use 12 floats a vertex: for each colour channel
// (r, g, b) four coefficients c0..c3 of a cubic in x = R·E, in linear RGB [0, 1]:
//   cubic:     f(x)       = c0 + c1 x + c2 x² + c3 x³                  (the paper's model)
//   cos-cubic: f(x, N·L)  = max(N·L, 0) · (c0 + c1 x + c2 x² + c3 x³)
// with R = 2 (N·L) N − L, E the unit vector from the surface to the camera centre.
#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace relume::model {

enum class ReflectanceModel { Cubic, CosCubic };

constexpr int kCoefficientsPerChannel = 4;
constexpr int kCoefficientsPerVertex = 12;
using Coefficients = std::array<float, kCoefficientsPerVertex>;  // r0..r3 g0..g3 b0..b3

std::string_view modelName(ReflectanceModel m);  // "cubic" | "cos-cubic"
std::optional<ReflectanceModel> parseModel(std::string_view name);

// The model's weight on the polynomial: 1 for cubic, max(N·L, 0) for cos-cubic.
inline float modelWeight(ReflectanceModel m, float nDotL) {
    return m == ReflectanceModel::Cubic ? 1.0f : (nDotL > 0 ? nDotL : 0.0f);
}

inline float evalCubic(const float* c, float x) { return c[0] + x * (c[1] + x * (c[2] + x * c[3])); }

// Linear RGB, not clamped.
inline std::array<float, 3> evaluate(ReflectanceModel m, const Coefficients& c, float x,
                                     float nDotL) {
    const float w = modelWeight(m, nDotL);
    return {w * evalCubic(&c[0], x), w * evalCubic(&c[4], x), w * evalCubic(&c[8], x)};
}

}  // namespace relume::model
