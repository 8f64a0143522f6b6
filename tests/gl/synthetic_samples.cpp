#include "gl/synthetic_samples.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "synth/shapes.h"

namespace relume::test {

// Photos of an icosphere from cameras and lights around it; vertex v is kept by a photo with a
// probability that depends on v, so sample counts range from none to all photos. A block of
// vertices only ever sees one light from nearly one direction (tiny spread of x).
SampleScene makeSampleScene(int photos, unsigned seed, int centres) {
    SampleScene s;
    s.mesh = synth::makeIcosphere(4);
    const std::size_t n = s.mesh.vertexCount();
    s.store = samples::SampleStore(n);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f), unit(0.0f, 1.0f);
    for (int p = 0; p < photos; ++p) {
        const Eigen::Vector3f light = Eigen::Vector3f(u(rng), u(rng), 1.0f).normalized();
        static const Eigen::Vector3f kCentres[3] = {{0.3f, -0.2f, 4.0f}, {3.5f, 0.4f, 2.0f}, {-2.5f, 1.0f, 3.0f}};
        const Eigen::Vector3f center = kCentres[p % std::max(1, std::min(centres, 3))];
        samples::PhotoSamples ps(p + 1, n, center, light);
        for (std::uint32_t v = 0; v < n; ++v) {
            const double keep = (v % 7) / 6.0;  // 0 … 1
            if (unit(rng) >= keep) continue;
            if (v % 11 == 0 && p > 0) continue;  // these see the first photo only (≤ 1 sample)
            const float base = 0.2f + 0.6f * unit(rng);
            ps.append(v, {static_cast<std::uint16_t>(base * 65535), static_cast<std::uint16_t>(base * 0.8f * 65535),
                          static_cast<std::uint16_t>(base * 0.5f * 65535)});
        }
        ps.finish();
        s.store.add(std::move(ps));
    }
    return s;
}

samples::SampleStore withRangeExponents(const samples::SampleStore& store) {
    samples::SampleStore out(store.vertexCount());
    int e = 0;
    for (const auto& p : store.photos()) {
        out.add(samples::PhotoSamples::fromParts(p.photoId(), p.vertexCount(), p.cameraCenter(), p.light(), e, p.bits(),
                                                 p.rgb()));
        e = (e + 1) % (samples::kMaxRangeExponent + 1);
    }
    return out;
}

std::pair<double, std::size_t> momentDifference(const samples::Moments& a, const samples::Moments& b) {
    double worst = 0;
    std::size_t counts = 0;
    for (std::size_t v = 0; v < a.vertexCount(); ++v) {
        counts += a.sampleCount(v) != b.sampleCount(v);
        const double scale = std::max(1e-12, std::abs(a[v].s[0]));
        for (int k = 0; k < 7; ++k) worst = std::max(worst, std::abs(a[v].s[k] - b[v].s[k]) / scale);
        for (int k = 0; k < 12; ++k) worst = std::max(worst, std::abs(a[v].t[k] - b[v].t[k]) / scale);
    }
    return {worst, counts};
}

void expectSameFit(const fit::FitResult& cpu, const fit::FitResult& gpu) {
    ASSERT_EQ(cpu.vertexCount(), gpu.vertexCount());
    std::size_t degreeMismatch = 0, stateMismatch = 0;
    double worst = 0;
    for (std::size_t v = 0; v < cpu.vertexCount(); ++v) {
        degreeMismatch += cpu.degree[v] != gpu.degree[v];
        stateMismatch += cpu.state[v] != gpu.state[v];
        for (int k = 0; k < 12; ++k) {
            const double a = cpu.coefficients[v][k], b = gpu.coefficients[v][k];
            worst = std::max(worst, std::abs(a - b) / std::max(1.0, std::abs(a)));
        }
    }
    EXPECT_EQ(degreeMismatch, 0u);
    EXPECT_EQ(stateMismatch, 0u);
    // Ill-conditioned vertices (few samples, a pivot near the limit) amplify rounding by up to
    // 1e8: equal to 1e-4 needs the same operations in the same order (`precise` in the shader).
    EXPECT_LE(worst, 1e-4) << "largest relative coefficient difference";
}

}  // namespace relume::test
