#pragma once
// A folder as a source of shots, for cameras tethered by other software or by a Wi-Fi card: a
// file is taken once it is complete (its size unchanged for a while and the image readable to its
// end), each file once, oldest first.
#include <chrono>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "base/error.h"

namespace relume::capture {

class WatchFolder {
public:
    // `taken`: names already in the project (not taken again after a restart).
    WatchFolder(std::filesystem::path folder, std::set<std::string> taken = {},
                std::chrono::milliseconds stableFor = std::chrono::milliseconds(500));

    // Files that became complete since the last call, oldest first. Fails (NotFound) when the
    // folder is gone (an unmounted card, a network share that dropped).
    Expected<std::vector<std::filesystem::path>> poll();
    // Marks a file as handled (taken, or refused for good) so it is not offered again.
    void markTaken(const std::filesystem::path& file) { m_taken.insert(file.filename().string()); }
    const std::filesystem::path& folder() const { return m_folder; }

private:
    struct Growing {
        std::uintmax_t size = 0;
        std::filesystem::file_time_type mtime{};
        std::chrono::steady_clock::time_point stableSince{};
    };
    std::filesystem::path m_folder;
    std::set<std::string> m_taken;
    std::chrono::milliseconds m_stableFor;
    std::map<std::string, Growing> m_growing;
};

// Whether an image file is written to its end: JPEG ends with its end-of-image marker, PNG with
// its IEND chunk; other formats (TIFF, RAW) are decoded.
bool readableToEnd(const std::filesystem::path& file);

}  // namespace relume::capture
