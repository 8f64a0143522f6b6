#include "samples/moments.h"

#include <algorithm>
#include <cmath>

#include "base/parallel.h"

namespace relume::samples {

Moments::Moments(model::ReflectanceModel model, std::size_t vertexCount)
    : m_model(model), m_moments(vertexCount), m_counts(vertexCount, 0) {}

namespace {

// Float arithmetic spelled out operation by operation, which the GPU twin
// (shaders/accumulate_moments.comp) repeats with `precise`: both then round alike.
inline float dot3(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
    return (a.x() * b.x() + a.y() * b.y()) + a.z() * b.z();
}

// V = 2 (N·E) N − E, the eye vector reflected about the normal: x = R·E = L·V for every light,
// so V is computed once per vertex and camera centre and each sample costs two dot products.
inline Eigen::Vector3f reflectedEye(const Eigen::Vector3f& p, const Eigen::Vector3f& n,
                                    const Eigen::Vector3f& center) {
    const Eigen::Vector3f d = center - p;
    const float length = std::sqrt(dot3(d, d));
    const Eigen::Vector3f e(d.x() / length, d.y() / length, d.z() / length);
    const float twice = 2.0f * dot3(n, e);
    return {twice * n.x() - e.x(), twice * n.y() - e.y(), twice * n.z() - e.z()};
}

// The linear value of one 16-bit code of a photo's samples: 2^e / 65535, once per photo rather
// than a division per sample (exactly 1.0 / 65535.0 for e = 0, as it always was).
double sampleUnit(const PhotoSamples& photo) { return photo.rangeScale() / 65535.0; }

// The 19 sums of one vertex while its samples stream past; added to the store once. Kept in
// 4-wide vectors (GCC vector extensions: AVX2 registers where the clone allows, pairs of SSE2
// registers otherwise) so that a sample costs five multiply-adds, not nineteen.
// Declared with 8-byte alignment: arrays of accumulators then need no over-aligned allocation.
typedef double Double4 __attribute__((vector_size(32), aligned(8)));

struct Accumulator {
    Double4 sLow{}, sHigh{};   // Σ w² x^k, k = 0..3 and 4..7 (k = 7 unused)
    Double4 t[3]{};            // Σ w y_c x^k, k = 0..3
    std::uint32_t count = 0;

    // unit: the linear value of one 16-bit code of the photo (sampleUnit).
    void add(float x, float nl, const Rgb16& rgb, bool cosine, double sign, double unit) {
        const double w = cosine ? std::max(nl, 0.0f) : 1.0f;
        const double x1 = x, x2 = x1 * x1, x3 = x2 * x1, x4 = x2 * x2;  // a shallow tree
        const Double4 low = {1.0, x1, x2, x3};
        const Double4 high = low * x4;
        const double w2 = sign * w * w;
        sLow += w2 * low;
        sHigh += w2 * high;
        const double ws = w * sign * unit;
        for (int ch = 0; ch < 3; ++ch) t[ch] += (ws * rgb[ch]) * low;
        count += sign > 0 ? 1u : static_cast<std::uint32_t>(-1);
    }
    void storeTo(VertexMoments& m, std::uint32_t& c) const {
        for (int k = 0; k < 4; ++k) m.s[k] = sLow[k];
        for (int k = 0; k < 3; ++k) m.s[4 + k] = sHigh[k];
        for (int ch = 0; ch < 3; ++ch)
            for (int k = 0; k < 4; ++k) m.t[ch * 4 + k] = t[ch][k];
        c = count;
    }
    void addTo(VertexMoments& m, std::uint32_t& c) const {
        for (int k = 0; k < 4; ++k) m.s[k] += sLow[k];
        for (int k = 0; k < 3; ++k) m.s[4 + k] += sHigh[k];
        for (int ch = 0; ch < 3; ++ch)
            for (int k = 0; k < 4; ++k) m.t[ch * 4 + k] += t[ch][k];
        c += count;
    }
};

// What the hot loop reads of each photo, flat: no indirection per sample.
struct PhotoView {
    const std::uint64_t* bits;
    const std::uint32_t* rank;
    const Rgb16* rgb;
    Eigen::Vector3f light;
    std::uint32_t group;  // index of its camera centre
    double unit;          // sampleUnit of the photo
};

struct PhotoGroups {
    std::vector<Eigen::Vector3f> centers;  // one per group of photos sharing a camera centre
    std::vector<PhotoView> photos;
};

// A full refit, block by block: 256 vertices' sums stay in L1 while every photo's samples for the
// block stream past in order (a few cache lines per photo), instead of one stream per photo at
// once. Compiled twice, for AVX2 machines and for any x86-64, picked at run time.
constexpr std::size_t kBlock = 256;

// ThreadSanitizer instruments the ifunc resolver that target_clones makes, and that resolver runs
// while the program is being loaded, before the sanitizer's runtime exists: one plain version then.
#if defined(__SANITIZE_THREAD__)
#define RELUME_AVX2_CLONES
#else
#define RELUME_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#endif

RELUME_AVX2_CLONES
void buildRange(const model::Mesh& mesh, const PhotoGroups& groups, bool cosine, std::size_t begin,
                std::size_t end, VertexMoments* moments, std::uint32_t* counts) {
    const std::size_t groupCount = groups.centers.size();
    std::vector<Eigen::Vector3f> reflected(kBlock * groupCount);
    std::vector<Accumulator> acc(kBlock);
    for (std::size_t block = begin; block < end; block += kBlock) {
        const std::size_t blockEnd = std::min(end, block + kBlock);
        for (std::size_t v = block; v < blockEnd; ++v)
            for (std::size_t g = 0; g < groupCount; ++g)
                reflected[g * kBlock + (v - block)] = reflectedEye(mesh.positions[v], mesh.normals[v], groups.centers[g]);
        std::fill(acc.begin(), acc.end(), Accumulator{});
        for (const auto& photo : groups.photos) {
            const Eigen::Vector3f* refl = &reflected[photo.group * kBlock];
            // block is a multiple of 64, so words map to whole 64-vertex groups.
            std::size_t index = photo.rank[block >> 6];
            for (std::size_t w = block >> 6; (w << 6) < blockEnd; ++w) {
                std::uint64_t word = photo.bits[w];
                while (word) {
                    const std::size_t v = (w << 6) + static_cast<std::size_t>(std::countr_zero(word));
                    word &= word - 1;
                    const std::size_t i = v - block;
                    acc[i].add(dot3(photo.light, refl[i]), dot3(mesh.normals[v], photo.light), photo.rgb[index++],
                               cosine, +1.0, photo.unit);
                }
            }
        }
        for (std::size_t v = block; v < blockEnd; ++v) acc[v - block].storeTo(moments[v], counts[v]);
    }
}

}  // namespace

void Moments::accumulate(const model::Mesh& mesh, const PhotoSamples& photo, std::size_t begin,
                         std::size_t end, double sign) {
    const Eigen::Vector3f c = photo.cameraCenter();
    const Eigen::Vector3f l = photo.light();
    const bool cosine = m_model == model::ReflectanceModel::CosCubic;
    const Rgb16* rgb = photo.rgb().data();
    const double unit = sampleUnit(photo);
    forEachKept(photo, begin, end, [&](std::uint32_t v, std::size_t i) {
        const Eigen::Vector3f& n = mesh.normals[v];
        Accumulator a;
        a.add(dot3(l, reflectedEye(mesh.positions[v], n, c)), dot3(n, l), rgb[i], cosine, sign, unit);
        a.addTo(m_moments[v], m_counts[v]);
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

void Moments::addBorrowed(const model::Mesh& mesh, const SampleStore& store, const Propagation& propagation,
                          double sign, int threads) {
    const bool cosine = m_model == model::ReflectanceModel::CosCubic;
    parallelRanges(m_moments.size(), threads, [&](std::size_t begin, std::size_t end) {
        forEachBorrowed(propagation, begin, end, [&](std::size_t p, const BorrowedSample& b) {
            const PhotoSamples& photo = store.photos()[p];
            const Eigen::Vector3f& n = mesh.normals[b.origin];
            Accumulator a;
            a.add(dot3(photo.light(), reflectedEye(mesh.positions[b.origin], n, photo.cameraCenter())),
                  dot3(n, photo.light()), photo.rgb()[photo.indexOf(b.origin)], cosine, sign, sampleUnit(photo));
            a.addTo(m_moments[b.vertex], m_counts[b.vertex]);
        });
    });
}

std::vector<Eigen::Vector3f> cameraCenterGroups(const SampleStore& store, std::vector<std::uint32_t>& groupOf) {
    const auto& photos = store.photos();
    std::vector<Eigen::Vector3f> centers;
    groupOf.assign(photos.size(), 0);
    for (std::size_t p = 0; p < photos.size(); ++p) {
        std::uint32_t g = 0;
        while (g < centers.size() && centers[g] != photos[p].cameraCenter()) ++g;
        if (g == centers.size()) centers.push_back(photos[p].cameraCenter());
        groupOf[p] = g;
    }
    return centers;
}

std::vector<std::size_t> accumulationOrder(const SampleStore& store) {
    std::vector<std::uint32_t> groupOf;
    const auto centers = cameraCenterGroups(store, groupOf);
    std::vector<std::size_t> order;
    for (std::uint32_t g = 0; g < centers.size(); ++g)
        for (std::size_t p = 0; p < groupOf.size(); ++p)
            if (groupOf[p] == g) order.push_back(p);
    return order;
}

void Moments::resize(model::ReflectanceModel model, std::size_t vertexCount) {
    m_model = model;
    m_moments.resize(vertexCount);
    m_counts.resize(vertexCount);
}

Moments Moments::build(model::ReflectanceModel model, const model::Mesh& mesh,
                       const SampleStore& store, int threads) {
    Moments m;
    m.rebuild(model, mesh, store, threads);
    return m;
}

void Moments::rebuild(model::ReflectanceModel model, const model::Mesh& mesh, const SampleStore& store,
                      int threads) {
    m_model = model;
    // Every entry is overwritten below: resize without clearing what is reused.
    m_moments.resize(mesh.vertexCount());
    m_counts.resize(mesh.vertexCount());
    const auto& photos = store.photos();
    const bool cosine = model == model::ReflectanceModel::CosCubic;
    // Photos grouped by camera centre (the photos of a view share it): V once per vertex and group.
    PhotoGroups groups;
    std::vector<std::uint32_t> groupOf;
    groups.centers = cameraCenterGroups(store, groupOf);
    for (std::size_t p : accumulationOrder(store))
        groups.photos.push_back(
            {photos[p].bits().data(), photos[p].rank().data(), photos[p].rgb().data(), photos[p].light(), groupOf[p],
             sampleUnit(photos[p])});
    parallelRanges(
        m_moments.size(), threads,
        [&](std::size_t begin, std::size_t end) {
            buildRange(mesh, groups, cosine, begin, end, m_moments.data(), m_counts.data());
        },
        64);
}

}  // namespace relume::samples
