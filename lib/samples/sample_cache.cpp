#include "samples/sample_cache.h"

#include <cstring>
#include <fstream>
#include <string>

#include "io/atomic_file.h"

namespace relume::samples {

namespace {
constexpr char kMagic[4] = {'R', 'L', 'M', 'S'};
constexpr std::uint32_t kVersion = 2;

template <class T>
void put(std::string& out, const T& value) {
    out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

template <class T>
bool get(std::ifstream& in, T& value) {
    return static_cast<bool>(in.read(reinterpret_cast<char*>(&value), sizeof(T)));
}
}  // namespace

std::uint64_t fingerprint(const void* data, std::size_t size, std::uint64_t seed) {
    std::uint64_t h = seed;
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

// The projection's counts in the file's order.
std::size_t* countsOf(ProjectionStats& s, int k) {
    std::size_t* fields[] = {&s.facing, &s.visible, &s.inImage, &s.lit, &s.saturated, &s.beyondRange, &s.kept};
    return fields[k];
}
constexpr int kCounts = 7;

Status writeSampleCache(const std::filesystem::path& path, const PhotoSamples& s,
                        std::uint64_t key, const ProjectionStats& stats) {
    std::string out;
    out.reserve(64 + s.bits().size() * 8 + s.rgb().size() * 6);
    out.append(kMagic, 4);
    put(out, kVersion);
    put(out, key);
    put(out, static_cast<std::uint64_t>(s.vertexCount()));
    put(out, static_cast<std::int32_t>(s.photoId()));
    for (int k = 0; k < 3; ++k) put(out, s.cameraCenter()[k]);
    for (int k = 0; k < 3; ++k) put(out, s.light()[k]);
    put(out, static_cast<std::int32_t>(s.rangeExponent()));
    ProjectionStats counts = stats;
    for (int k = 0; k < kCounts; ++k) put(out, static_cast<std::uint64_t>(*countsOf(counts, k)));
    put(out, static_cast<std::uint64_t>(s.keptCount()));
    out.append(reinterpret_cast<const char*>(s.bits().data()), s.bits().size() * sizeof(std::uint64_t));
    out.append(reinterpret_cast<const char*>(s.rgb().data()), s.rgb().size() * sizeof(Rgb16));
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    return io::writeFileAtomic(path, out);
}

std::optional<PhotoSamples> readSampleCache(const std::filesystem::path& path, std::uint64_t key,
                                            std::size_t vertexCount, ProjectionStats* stats) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    char magic[4];
    std::uint32_t version = 0;
    std::uint64_t fileKey = 0, count = 0, kept = 0;
    std::int32_t photoId = 0;
    Eigen::Vector3f center, light;
    if (!in.read(magic, 4) || std::memcmp(magic, kMagic, 4) != 0) return std::nullopt;
    if (!get(in, version) || version != kVersion || !get(in, fileKey) || fileKey != key) return std::nullopt;
    if (!get(in, count) || count != vertexCount || !get(in, photoId)) return std::nullopt;
    for (int k = 0; k < 3; ++k) get(in, center[k]);
    for (int k = 0; k < 3; ++k) get(in, light[k]);
    std::int32_t exponent = 0;
    if (!get(in, exponent) || exponent < 0 || exponent > kMaxRangeExponent) return std::nullopt;
    ProjectionStats counts;
    for (int k = 0; k < kCounts; ++k) {
        std::uint64_t c = 0;
        if (!get(in, c)) return std::nullopt;
        *countsOf(counts, k) = static_cast<std::size_t>(c);
    }
    if (!get(in, kept) || kept > count) return std::nullopt;
    std::vector<std::uint64_t> bits((count + 63) / 64);
    std::vector<Rgb16> rgb(kept);
    if (!in.read(reinterpret_cast<char*>(bits.data()), static_cast<std::streamsize>(bits.size() * 8)))
        return std::nullopt;
    if (!in.read(reinterpret_cast<char*>(rgb.data()), static_cast<std::streamsize>(rgb.size() * sizeof(Rgb16))))
        return std::nullopt;
    std::uint64_t set = 0;
    for (auto w : bits) set += static_cast<std::uint64_t>(std::popcount(w));
    if (set != kept) return std::nullopt;
    if (stats) *stats = counts;
    return PhotoSamples::fromParts(photoId, count, center, light, exponent, std::move(bits), std::move(rgb));
}

}  // namespace relume::samples
