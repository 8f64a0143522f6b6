#pragma once
// The sample store: every kept sample (METHOD.md "One sample"), compactly. Samples are grouped per
// photo: a bit per vertex says whether the photo kept a sample for it, and the kept samples' RGB
// follow in vertex order as linear 16-bit values (6 bytes a sample), codes 0..65535 for 0..2^e with
// the photo's range exponent e (0 unless a colour correction lifts its white above 1). x = R·E is not stored: it is
// recomputed from the vertex and the photo's camera centre and light, which also keeps samples
// correct when a photo's light or camera is corrected later. Per-vertex access goes through a
// rank index (kept samples before each 64-vertex word).
// Memory: 6 bytes per kept sample + 1.5 bits per vertex and photo.
#include <Eigen/Core>
#include <array>
#include <bit>
#include <cstdint>
#include <vector>

namespace relume::samples {

using Rgb16 = std::array<std::uint16_t, 3>;  // linear, 0..65535 ↔ 0..2^e (PhotoSamples::rangeExponent)

// The largest range exponent: a colour correction may multiply the photo's white by up to 16.
constexpr int kMaxRangeExponent = 4;

// x = R·E with R = 2 (N·L) N − L: expanded, x = 2 (N·L)(N·E) − L·E.
inline float reflectedDotEye(const Eigen::Vector3f& n, const Eigen::Vector3f& l,
                             const Eigen::Vector3f& e) {
    return 2.0f * n.dot(l) * n.dot(e) - l.dot(e);
}

class PhotoSamples {
public:
    PhotoSamples() = default;
    PhotoSamples(int photoId, std::size_t vertexCount, Eigen::Vector3f cameraCenter,
                 Eigen::Vector3f light, int rangeExponent = 0);

    int photoId() const { return m_photoId; }
    const Eigen::Vector3f& cameraCenter() const { return m_center; }
    const Eigen::Vector3f& light() const { return m_light; }
    std::size_t vertexCount() const { return m_vertexCount; }
    std::size_t keptCount() const { return m_rgb.size(); }
    // The stored codes span 0..2^rangeExponent of linear value: the value of a code is
    // code · rangeScale() / 65535 (0 for every photo without a colour correction that needs it).
    int rangeExponent() const { return m_rangeExponent; }
    double rangeScale() const { return static_cast<double>(1u << m_rangeExponent); }

    // Building: samples must be appended in increasing vertex order, then finish() called.
    void append(std::uint32_t vertex, const Rgb16& rgb);
    void finish();

    bool has(std::uint32_t v) const { return (m_bits[v >> 6] >> (v & 63)) & 1u; }
    // Index of vertex v's sample in rgb(); only valid when has(v).
    std::size_t indexOf(std::uint32_t v) const {
        const std::uint64_t below = m_bits[v >> 6] & ((std::uint64_t{1} << (v & 63)) - 1);
        return m_rank[v >> 6] + static_cast<std::size_t>(std::popcount(below));
    }
    const std::vector<std::uint64_t>& bits() const { return m_bits; }
    const std::vector<std::uint32_t>& rank() const { return m_rank; }
    const std::vector<Rgb16>& rgb() const { return m_rgb; }

    std::size_t memoryBytes() const;

    // Raw access for the cache reader (validated there).
    static PhotoSamples fromParts(int photoId, std::size_t vertexCount, Eigen::Vector3f center,
                                  Eigen::Vector3f light, int rangeExponent, std::vector<std::uint64_t> bits,
                                  std::vector<Rgb16> rgb);

private:
    int m_photoId = 0;
    std::size_t m_vertexCount = 0;
    Eigen::Vector3f m_center = Eigen::Vector3f::Zero(), m_light = Eigen::Vector3f::UnitZ();
    int m_rangeExponent = 0;
    std::vector<std::uint64_t> m_bits;
    std::vector<std::uint32_t> m_rank;
    std::vector<Rgb16> m_rgb;
};

class SampleStore {
public:
    explicit SampleStore(std::size_t vertexCount = 0) : m_vertexCount(vertexCount) {}

    std::size_t vertexCount() const { return m_vertexCount; }
    const std::vector<PhotoSamples>& photos() const { return m_photos; }
    const PhotoSamples* find(int photoId) const;

    // Replaces the photo's samples if it is already present.
    void add(PhotoSamples samples);
    bool remove(int photoId);

    std::size_t keptCount() const;
    std::size_t memoryBytes() const;

private:
    std::size_t m_vertexCount;
    std::vector<PhotoSamples> m_photos;
};

}  // namespace relume::samples
