#pragma once
// What the next-light suggestion knows of a view (suggest/next_light.cpp), shared with the GPU
// twin of its scoring (suggest/gpu_scoring.cpp): the visible vertices with their sorted sample
// angles θ (CSR), their eye vectors and θ_max.
#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

namespace relume::suggest {

struct ViewSamples {
    std::vector<std::uint32_t> vertices;
    std::vector<Eigen::Vector3f> eyes;
    std::vector<float> thetaMax;
    std::vector<std::uint32_t> offsets;  // vertices.size() + 1
    std::vector<float> angles;
};

// acos to 2e-8 radians (Abramowitz & Stegun 4.4.46), below float precision, at a fraction of
// std::acos's cost: the suggestion takes one per sample of every visible vertex. The GPU scoring
// evaluates the same polynomial (shaders/score_lights.comp).
inline float acosFast(float x) {
    const float a = std::abs(x);
    const float p = 1.5707963050f + a * (-0.2145988016f + a * (0.0889789874f + a * (-0.0501743046f +
                    a * (0.0308918810f + a * (-0.0170881256f + a * (0.0066700901f + a * -0.0012624911f))))));
    const float r = std::sqrt(1.0f - a) * p;
    return x >= 0 ? r : std::numbers::pi_v<float> - r;
}

}  // namespace relume::suggest
