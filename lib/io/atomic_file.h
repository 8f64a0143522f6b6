#pragma once
// Crash-safe file writes: the data goes to a temporary file beside the target, is fsync'ed, then
// renamed over the target and the folder is fsync'ed. At any moment the target holds either the
// old or the new content, never a mix.
#include <filesystem>
#include <string_view>

#include "base/error.h"

namespace relume::io {

// `bytes` may hold binary data.
Status writeFileAtomic(const std::filesystem::path& target, std::string_view bytes);

// Reads a whole file; the error names the file.
Expected<std::string> readFile(const std::filesystem::path& path);

// Copies a file with fsync, via a temporary name, so a half-copied file never appears.
Status copyFileAtomic(const std::filesystem::path& from, const std::filesystem::path& to);

// fsync of a folder: a rename, link or removal in it is durable once this returns.
Status fsyncFolder(const std::filesystem::path& folder);

}  // namespace relume::io
