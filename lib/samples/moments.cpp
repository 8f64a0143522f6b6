#include "samples/moments.h"

#include <algorithm>

#include "base/parallel.h"

namespace relume::samples {

Moments::Moments(model::ReflectanceModel model, std::size_t vertexCount)
    : m_model(model), m_moments(vertexCount), m_counts(vertexCount, 0) {}

void Moments::accumulate(const model::Mesh& mesh, const PhotoSamples& photo, std::size_t begin,
                         std::size_t end, double sign) {
    const Eigen::Vector3f c = photo.cameraCenter();
    const Eigen::Vector3f l = photo.light();
    const bool cosine = m_model == model::ReflectanceModel::CosCubic;
    const auto& rgb = photo.rgb();
    constexpr double kScale = 1.0 / 65535.0;
    forEachKept(photo, begin, end, [&](std::uint32_t v, std::size_t i) {
        const Eigen::Vector3f& n = mesh.normals[v];
        const Eigen::Vector3f e = (c - mesh.positions[v]).normalized();
        const float nl = n.dot(l);
        const double x = reflectedDotEye(n, l, e);
        const double w = cosine ? std::max(nl, 0.0f) : 1.0;
        const double w2 = sign * w * w;
        VertexMoments& m = m_moments[v];
        double xk = 1.0;
        for (int k = 0; k < 7; ++k, xk *= x) m.s[k] += w2 * xk;
        const double wy[3] = {sign * w * rgb[i][0] * kScale, sign * w * rgb[i][1] * kScale,
                              sign * w * rgb[i][2] * kScale};
        xk = 1.0;
        for (int k = 0; k < 4; ++k, xk *= x) {
            m.t[k] += wy[0] * xk;
            m.t[4 + k] += wy[1] * xk;
            m.t[8 + k] += wy[2] * xk;
        }
        m_counts[v] += sign > 0 ? 1u : static_cast<std::uint32_t>(-1);
    });
}

void Moments::add(const model::Mesh& mesh, const PhotoSamples& photo, int threads) {
    parallelRanges(
        m_moments.size(), threads,
        [&](std::size_t b, std::size_t e) { accumulate(mesh, photo, b, e, +1.0); }, 64);
}

void Moments::subtract(const model::Mesh& mesh, const PhotoSamples& photo, int threads) {
    parallelRanges(
        m_moments.size(), threads,
        [&](std::size_t b, std::size_t e) { accumulate(mesh, photo, b, e, -1.0); }, 64);
}

Moments Moments::build(model::ReflectanceModel model, const model::Mesh& mesh,
                       const SampleStore& store, int threads) {
    Moments m(model, mesh.vertexCount());
    // 2048 vertices × 156 bytes ≈ 320 KB of moments: stays in L2 while all photos pass over it.
    constexpr std::size_t kBlock = 2048;
    parallelRanges(
        m.m_moments.size(), threads,
        [&](std::size_t b, std::size_t e) {
            for (std::size_t blockBegin = b; blockBegin < e; blockBegin += kBlock) {
                const std::size_t blockEnd = std::min(e, blockBegin + kBlock);
                for (const auto& photo : store.photos())
                    m.accumulate(mesh, photo, blockBegin, blockEnd, +1.0);
            }
        },
        64);
    return m;
}

}  // namespace relume::samples
