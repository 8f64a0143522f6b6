#pragma once
// RTI light files (.lp): a first line with the count, then one line per image:
// `filename lx ly lz`, directions in the view's camera frame with x right, y up, z towards the
// camera. Real files have quirks, which the reader accepts and reports in `notes`:
//   - a count line with trailing spaces, or a count that differs from the lines listed;
//   - vectors that are not unit length (they are normalised);
//   - relative, absolute or Windows paths (entries are matched by base name);
//   - blank lines and Windows line endings.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"

namespace relume::io {

struct LpEntry {
    std::string path;       // as written in the file
    std::string baseName;   // file name without folders (either slash)
    Eigen::Vector3d light;  // unit, lp frame
    double lengthAsRead = 1.0;
};

struct LpFile {
    std::vector<LpEntry> entries;
    long declaredCount = 0;          // what the count line says
    std::vector<std::string> notes;  // quirks found and what was done about them

    // nullptr when no entry has this base name (compared case-sensitively, then ignoring case).
    const LpEntry* find(const std::string& baseName) const;
};

std::string baseNameOf(const std::string& anyPath);

Expected<LpFile> parseLp(const std::string& text, const std::string& sourceName);
Expected<LpFile> readLp(const std::filesystem::path& path);
Status writeLp(const std::filesystem::path& path, const std::vector<LpEntry>& entries);

}  // namespace relume::io
