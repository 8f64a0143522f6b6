#pragma once
// On-disk cache of one photo's samples (derived data: deleting it only costs a re-projection).
// Binary, little-endian: "RLMS", u32 version (3), u64 key, u64 vertexCount, i32 photoId,
// f32[3] camera centre, f32[3] light, i32 range exponent, u64[7] the projection's counts (facing,
// visible, in image, lit, saturated, beyond range, kept), u64 keptCount, u64 bit
// words[(vertexCount+63)/64], u16[3] rgb × keptCount, u32 CRC-32 (zlib) of every byte before it.
// The key fingerprints every input of the projection; a mismatch means stale, and the caller
// re-projects. The checksum catches damage (a flipped bit, a sector of another file): a cache
// that fails it is treated as absent and rebuilt, never read.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "base/error.h"
#include "samples/projection.h"
#include "samples/sample_store.h"

namespace relume::samples {

Status writeSampleCache(const std::filesystem::path& path, const PhotoSamples& samples,
                        std::uint64_t key, const ProjectionStats& stats = {});

// nullopt when the file is absent, stale (other key or vertex count), damaged (checksum, size,
// counts) or of an older format. stats: the projection's counts, when wanted.
std::optional<PhotoSamples> readSampleCache(const std::filesystem::path& path, std::uint64_t key,
                                            std::size_t vertexCount, ProjectionStats* stats = nullptr);

// For `relume check`: the photo id of a cache file that is whole for a mesh of `vertexCount`
// vertices (size, checksum, format version, counts), whatever inputs it was made from; else what
// is wrong with it.
Expected<int> inspectSampleCache(const std::filesystem::path& path, std::size_t vertexCount);

// FNV-1a, for cache keys.
std::uint64_t fingerprint(const void* data, std::size_t size, std::uint64_t seed = 1469598103934665603ull);

}  // namespace relume::samples
