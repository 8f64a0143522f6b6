#include "samples/sample_store.h"

#include <algorithm>
#include <cassert>

namespace relume::samples {

PhotoSamples::PhotoSamples(int photoId, std::size_t vertexCount, Eigen::Vector3f cameraCenter,
                           Eigen::Vector3f light, int rangeExponent)
    : m_photoId(photoId),
      m_vertexCount(vertexCount),
      m_center(cameraCenter),
      m_light(light),
      m_rangeExponent(std::clamp(rangeExponent, 0, kMaxRangeExponent)),
      m_bits((vertexCount + 63) / 64, 0) {}

void PhotoSamples::append(std::uint32_t vertex, const Rgb16& rgb) {
    assert(vertex < m_vertexCount);
    m_bits[vertex >> 6] |= std::uint64_t{1} << (vertex & 63);
    m_rgb.push_back(rgb);
}

void PhotoSamples::finish() {
    m_rank.resize(m_bits.size());
    std::uint32_t running = 0;
    for (std::size_t w = 0; w < m_bits.size(); ++w) {
        m_rank[w] = running;
        running += static_cast<std::uint32_t>(std::popcount(m_bits[w]));
    }
    m_rgb.shrink_to_fit();
}

std::size_t PhotoSamples::memoryBytes() const {
    return m_bits.size() * sizeof(std::uint64_t) + m_rank.size() * sizeof(std::uint32_t) +
           m_rgb.size() * sizeof(Rgb16) + sizeof(*this);
}

PhotoSamples PhotoSamples::fromParts(int photoId, std::size_t vertexCount, Eigen::Vector3f center,
                                     Eigen::Vector3f light, int rangeExponent, std::vector<std::uint64_t> bits,
                                     std::vector<Rgb16> rgb) {
    PhotoSamples p(photoId, vertexCount, center, light, rangeExponent);
    p.m_bits = std::move(bits);
    p.m_rgb = std::move(rgb);
    p.finish();
    return p;
}

const PhotoSamples* SampleStore::find(int photoId) const {
    for (const auto& p : m_photos)
        if (p.photoId() == photoId) return &p;
    return nullptr;
}

void SampleStore::add(PhotoSamples samples) {
    for (auto& p : m_photos)
        if (p.photoId() == samples.photoId()) {
            p = std::move(samples);
            return;
        }
    m_photos.push_back(std::move(samples));
}

bool SampleStore::remove(int photoId) {
    const auto it = std::find_if(m_photos.begin(), m_photos.end(),
                                 [&](const PhotoSamples& p) { return p.photoId() == photoId; });
    if (it == m_photos.end()) return false;
    m_photos.erase(it);
    return true;
}

std::size_t SampleStore::keptCount() const {
    std::size_t n = 0;
    for (const auto& p : m_photos) n += p.keptCount();
    return n;
}

std::size_t SampleStore::memoryBytes() const {
    std::size_t n = sizeof(*this);
    for (const auto& p : m_photos) n += p.memoryBytes();
    return n;
}

}  // namespace relume::samples
