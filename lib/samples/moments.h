#pragma once
// Per-vertex moments of the samples: all a least-squares fit of the cubic needs (METHOD.md).
// With the model's weight w (1 for cubic, N·L for cos-cubic) and y the linear colour:
//   s[k] = Σ w² x^k        k = 0..6
//   t[c][k] = Σ w y_c x^k  k = 0..3, c = r, g, b
// 19 numbers a vertex. Adding a photo adds to them: O(kept samples of that photo).
#include <array>
#include <cstdint>
#include <vector>

#include "model/mesh.h"
#include "model/reflectance.h"
#include "samples/propagation.h"
#include "samples/sample_store.h"

namespace relume::samples {

struct VertexMoments {
    std::array<double, 7> s{};
    std::array<double, 12> t{};  // r0..r3 g0..g3 b0..b3
};

class Moments {
public:
    Moments() = default;
    Moments(model::ReflectanceModel model, std::size_t vertexCount);

    // Rebuilds from every photo of the store, vertex block by block so that each block's moments
    // stay in cache while all photos stream past.
    static Moments build(model::ReflectanceModel model, const model::Mesh& mesh,
                         const SampleStore& store, int threads);
    // The same, into this object's storage (no new allocation when the size is unchanged: a
    // refit in a running session does not pay for fresh pages).
    void rebuild(model::ReflectanceModel model, const model::Mesh& mesh, const SampleStore& store,
                 int threads);

    void add(const model::Mesh& mesh, const PhotoSamples& photo, int threads);
    // Inverse of add (up to rounding); used when a photo is removed or its light corrected.
    void subtract(const model::Mesh& mesh, const PhotoSamples& photo, int threads);

    // Borrowed samples (samples/propagation.h) added (sign +1) or taken out again (−1): each
    // with its origin's x and N·L and colour, into the receiving vertex's sums. `store` is the
    // one the propagation was computed from.
    void addBorrowed(const model::Mesh& mesh, const SampleStore& store, const Propagation& propagation,
                     double sign, int threads = 1);

    model::ReflectanceModel model() const { return m_model; }
    // For the GPU twin, which computes the sums elsewhere: sized storage to write into.
    void resize(model::ReflectanceModel model, std::size_t vertexCount);
    VertexMoments* data() { return m_moments.data(); }
    std::uint32_t* countData() { return m_counts.data(); }
    std::size_t vertexCount() const { return m_moments.size(); }
    const VertexMoments& operator[](std::size_t v) const { return m_moments[v]; }
    std::uint32_t sampleCount(std::size_t v) const { return m_counts[v]; }
    const std::vector<std::uint32_t>& sampleCounts() const { return m_counts; }

private:
    void accumulate(const model::Mesh& mesh, const PhotoSamples& photo, std::size_t begin,
                    std::size_t end, double sign);

    model::ReflectanceModel m_model = model::ReflectanceModel::CosCubic;
    std::vector<VertexMoments> m_moments;
    std::vector<std::uint32_t> m_counts;
};

// The order in which a full rebuild adds the store's photos (grouped by camera centre, then in
// store order), which the GPU twin follows so that both sum in the same order.
std::vector<std::size_t> accumulationOrder(const SampleStore& store);
// The photos' distinct camera centres in that order, and each photo's index among them.
std::vector<Eigen::Vector3f> cameraCenterGroups(const SampleStore& store, std::vector<std::uint32_t>& groupOf);

// Calls fn(vertex, sampleIndex) for every vertex in [begin, end) that the photo kept.
template <class Fn>
void forEachKept(const PhotoSamples& photo, std::size_t begin, std::size_t end, Fn&& fn) {
    const auto& bits = photo.bits();
    for (std::size_t w = begin >> 6; w < bits.size() && (w << 6) < end; ++w) {
        std::uint64_t word = bits[w];
        if (!word) continue;
        // Mask off vertices outside [begin, end) in the first and last words.
        if ((w << 6) < begin) word &= ~std::uint64_t{0} << (begin & 63);
        if (((w + 1) << 6) > end && (end & 63)) word &= (std::uint64_t{1} << (end & 63)) - 1;
        if (!word) continue;
        // Kept vertices inside the range are consecutive in rgb(): count on from the first.
        std::size_t index = photo.indexOf(static_cast<std::uint32_t>((w << 6) + std::countr_zero(word)));
        while (word) {
            const int bit = std::countr_zero(word);
            fn(static_cast<std::uint32_t>((w << 6) + bit), index);
            ++index;
            word &= word - 1;
        }
    }
}

}  // namespace relume::samples
