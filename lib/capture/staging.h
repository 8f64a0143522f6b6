#pragma once
// Files on their way into a project: each is written to incoming/NAME.partial inside the project,
// checked, fsynced and renamed to NAME, so a staged file without ".partial" is always complete.
// Only then is it registered (pipeline::Session::registerCapture), which removes it from incoming/.
// After a crash, recoverIncoming() drops the partial files and hands back the complete ones.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"
#include "capture/camera.h"

namespace relume::capture {

struct StagedFile {
    std::filesystem::path path;  // inside the project's incoming/ folder
    int view = 0;                // the view it is for
    std::string originalName;    // the camera's (or the watched file's) name
    std::uint64_t bytes = 0;
    double seconds = 0;          // download (or copy) time
};

std::filesystem::path incomingFolder(const std::filesystem::path& project);

// Space the disk must keep free beyond a file's size before a download starts.
constexpr std::uint64_t kDiskReserveBytes = 64ull << 20;

// Downloads one camera file into the project for `view`. Fails with DiskFull before writing when
// the project's disk lacks room (the file stays on the camera), and, with the file removed, when
// the bytes written differ from the size the camera gives (a 0-byte or cut-off download).
Expected<StagedFile> downloadToProject(Camera& camera, const CameraFile& file, const std::filesystem::path& project,
                                       int view);
// Copies a finished file (a watch folder's) into the project the same way.
Expected<StagedFile> copyToProject(const std::filesystem::path& source, const std::filesystem::path& project, int view);

struct Recovery {
    std::vector<StagedFile> complete;           // to register, oldest first
    std::vector<std::string> partialsRemoved;   // file names of cut-off downloads
};
// What a crash left in incoming/: partial downloads are deleted (their shots are still on the
// camera's card or in the watch folder), complete ones returned.
Recovery recoverIncoming(const std::filesystem::path& project);

}  // namespace relume::capture
