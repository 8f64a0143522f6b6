#include "samples/sample_cache.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <zlib.h>

#include "io/atomic_file.h"

namespace relume::samples {

namespace {
constexpr char kMagic[4] = {'R', 'L', 'M', 'S'};
constexpr std::uint32_t kVersion = 3;
// magic, version, key, vertex count, photo id, centre, light, exponent, counts, kept count
constexpr std::size_t kHeaderBytes = 4 + 4 + 8 + 8 + 4 + 12 + 12 + 4 + 7 * 8 + 8;

template <class T>
void put(std::string& out, const T& value) {
    out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

// Reads the file's bytes in order, refusing to read past its end.
struct Reader {
    const char* data;
    std::size_t size, at = 0;
    bool bytes(void* out, std::size_t n) {
        if (n > size - at) return false;
        std::memcpy(out, data + at, n);
        at += n;
        return true;
    }
    template <class T>
    bool get(T& value) {
        return bytes(&value, sizeof(T));
    }
};

std::uint32_t crcOf(const char* data, std::size_t size) {
    uLong crc = crc32_z(0L, Z_NULL, 0);
    return static_cast<std::uint32_t>(crc32_z(crc, reinterpret_cast<const Bytef*>(data), size));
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
    put(out, crcOf(out.data(), out.size()));
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
    return io::writeFileAtomic(path, out);
}

namespace {

// A cache of a mesh of vertexCount vertices holds between these many bytes (no sample, one per vertex).
std::uint64_t leastCacheBytes(std::size_t vertexCount) {
    return kHeaderBytes + (vertexCount + 63) / 64 * 8 + sizeof(std::uint32_t);
}
std::uint64_t mostCacheBytes(std::size_t vertexCount) { return leastCacheBytes(vertexCount) + vertexCount * sizeof(Rgb16); }

// The file's bytes decoded, or why they cannot be: wrong size for the mesh, failed checksum,
// another format version, counts that disagree. key: the inputs' fingerprint wanted (nullptr:
// any, as `relume check` inspects a cache without the session's inputs).
Expected<PhotoSamples> decode(const std::string& bytes, std::size_t vertexCount, const std::uint64_t* key,
                              ProjectionStats* stats) {
    // Nothing is decoded from a file that fails its checksum: a flipped bit in the colours would
    // otherwise change the fit, with nothing to say so.
    if (bytes.size() < leastCacheBytes(vertexCount) || bytes.size() > mostCacheBytes(vertexCount))
        return fail(std::to_string(bytes.size()) + " bytes, not the size of a cache of this mesh");
    Reader r{bytes.data(), bytes.size() - sizeof(std::uint32_t)};
    std::uint32_t storedCrc = 0;
    std::memcpy(&storedCrc, bytes.data() + r.size, sizeof storedCrc);
    char magic[4];
    std::uint32_t version = 0;
    r.bytes(magic, 4);
    r.get(version);
    if (std::memcmp(magic, kMagic, 4) != 0) return fail("not a sample cache");
    if (version != kVersion) return fail("written by another Relume (cache format " + std::to_string(version) + ")");
    if (storedCrc != crcOf(bytes.data(), r.size)) return fail("damaged: its checksum does not match its bytes");

    std::uint64_t fileKey = 0, count = 0, kept = 0;
    std::int32_t photoId = 0, exponent = 0;
    Eigen::Vector3f center, light;
    r.get(fileKey);
    if (key && fileKey != *key) return fail("stale: made from other inputs");
    if (!r.get(count) || count != vertexCount || !r.get(photoId)) return fail("made for another mesh");
    for (int k = 0; k < 3; ++k) r.get(center[k]);
    for (int k = 0; k < 3; ++k) r.get(light[k]);
    if (!r.get(exponent) || exponent < 0 || exponent > kMaxRangeExponent) return fail("inconsistent: range exponent");
    ProjectionStats counts;
    for (int k = 0; k < kCounts; ++k) {
        std::uint64_t c = 0;
        r.get(c);
        *countsOf(counts, k) = static_cast<std::size_t>(c);
    }
    if (!r.get(kept) || kept > count) return fail("inconsistent: more samples than vertices");
    std::vector<std::uint64_t> bits((count + 63) / 64);
    std::vector<Rgb16> rgb(kept);
    if (!r.bytes(bits.data(), bits.size() * sizeof(std::uint64_t)) || !r.bytes(rgb.data(), rgb.size() * sizeof(Rgb16)) ||
        r.at != r.size)
        return fail("inconsistent: its size disagrees with its sample count");
    std::uint64_t set = 0;
    for (auto w : bits) set += static_cast<std::uint64_t>(std::popcount(w));
    if (set != kept) return fail("inconsistent: its vertex mask disagrees with its sample count");
    if (stats) *stats = counts;
    return PhotoSamples::fromParts(photoId, count, center, light, exponent, std::move(bits), std::move(rgb));
}

Expected<std::string> fileBytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) return fail(ErrorCode::NotFound, "absent");
    const std::streamoff size = in.tellg();
    std::string bytes(static_cast<std::size_t>(std::max<std::streamoff>(size, 0)), '\0');
    in.seekg(0);
    if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()))) return fail(ErrorCode::Unreadable, "unreadable");
    return bytes;
}

}  // namespace

std::optional<PhotoSamples> readSampleCache(const std::filesystem::path& path, std::uint64_t key,
                                            std::size_t vertexCount, ProjectionStats* stats) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec || size > mostCacheBytes(vertexCount)) return std::nullopt;  // nothing huge is read
    auto bytes = fileBytes(path);
    if (!bytes) return std::nullopt;
    auto samples = decode(*bytes, vertexCount, &key, stats);
    if (!samples) return std::nullopt;
    return std::move(*samples);
}

Expected<int> inspectSampleCache(const std::filesystem::path& path, std::size_t vertexCount) {
    std::error_code ec;
    const auto size = std::filesystem::file_size(path, ec);
    if (ec) return fail(ErrorCode::Unreadable, "unreadable");
    if (size > mostCacheBytes(vertexCount))
        return fail(std::to_string(size) + " bytes, not the size of a cache of this mesh");
    auto bytes = fileBytes(path);
    if (!bytes) return std::unexpected(bytes.error());
    auto samples = decode(*bytes, vertexCount, nullptr, nullptr);
    if (!samples) return std::unexpected(samples.error());
    return samples->photoId();
}

}  // namespace relume::samples
