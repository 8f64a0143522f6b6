#pragma once
// A file's size and SHA-256, recorded when a photo enters a project so that `relume check` can
// tell the file it holds now from the one imported (a bad copy, a failing disk, a hand's edit).
#include <cstdint>
#include <filesystem>
#include <string>

#include "base/error.h"

namespace relume::io {

struct FileDigest {
    std::uint64_t bytes = 0;
    std::string sha256;  // lowercase hex, 64 digits
};

Expected<FileDigest> digestFile(const std::filesystem::path& path);

}  // namespace relume::io
