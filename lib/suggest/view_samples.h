#pragma once
// What the next-light suggestion knows of a view (suggest/next_light.cpp), shared with the GPU
// twin of its scoring (suggest/gpu_scoring.cpp): the visible vertices with their sorted sample
// angles θ (CSR), their eye vectors and θ_max, and for the light measure which photos gave
// each a kept sample.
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
    // With SuggestMeasure::LightAngle only: per vertex, photoWords words of bits, bit i set when
    // the store's photo i kept a sample of it.
    std::uint32_t photoWords = 0;
    std::vector<std::uint32_t> photoBits;
    bool kept(std::size_t k, std::uint32_t photo) const {
        return (photoBits[k * photoWords + photo / 32] >> (photo % 32)) & 1u;
    }
};

// The light measure's view of a candidate: its cosine with every photo's light, and the photos
// within π/2 of it, nearest first.
struct LightOrder {
    std::vector<float> cosines;
    std::vector<std::uint32_t> photos;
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
