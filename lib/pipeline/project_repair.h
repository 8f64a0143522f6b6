#pragma once
// A project folder whose files went missing (copied without its photos/ or mesh/, files moved
// by hand): which files the manifest names that are not there, and bringing them back from a
// folder the user points at. Only files the manifest already names are restored, under its own
// paths: project.json is not changed, so there is nothing to journal.
#include <filesystem>
#include <string>
#include <vector>

#include "base/error.h"

namespace relume::pipeline {

struct MissingFiles {
    std::vector<std::string> files;  // relative to the project folder, the mesh first when missing
    bool mesh = false;               // the mesh is among them (the project cannot open without it)
    bool empty() const { return files.empty(); }
};

// Fails only when the manifest itself cannot be read.
Expected<MissingFiles> findMissingFiles(const std::filesystem::path& projectFolder);

struct RestoreReport {
    std::vector<std::string> restored, stillMissing;
    std::vector<std::string> notes;  // candidates refused, and why
};

// For each missing file, a file of the same name (the name the user gave it, or the project's own
// name for it) in `searchFolder` or its subfolders is copied into place: a photo only when it is
// an image of its view's size, the mesh only when it loads. Takes the project's lock (one writer).
Expected<RestoreReport> restoreMissingFiles(const std::filesystem::path& projectFolder,
                                            const std::filesystem::path& searchFolder);

}  // namespace relume::pipeline
