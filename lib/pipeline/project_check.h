#pragma once
// `relume check`: whether a project folder is whole and agrees with itself, and, asked to, what
// can be put right without losing anything (docs/project-format.md "Checking a project").
//
// Checked: the manifest reads; the journal reads and its last entry is the manifest as it is (else
// the manifest was changed outside Relume); the history files the journal names exist; the mesh
// loads; every photo and chart file is there, and each photo's size and SHA-256 are those recorded
// when it was imported; every sample cache is whole (size, checksum, format) and belongs to a photo
// of the project; files in photos/ that no photo names.
//
// Repaired (--repair), always under the project's lock: damaged or foreign caches removed (they
// are derived; the next fit rebuilds them); digests recorded for photos imported before Relume
// kept them (one derived journal entry); missing or damaged photos, the mesh and chart photos
// brought back from a folder the user names (`from`), a photo only when its bytes are those
// recorded, a damaged file kept aside under trash/damaged/. Nothing else is changed or removed.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"

namespace relume::pipeline {

struct CheckFinding {
    enum class Severity { Damage, Note };  // Damage: something of the project is lost or unusable
    Severity severity = Severity::Note;
    std::string area;      // "journal", "mesh", "photo", "chart", "cache", "lock"
    std::string file;      // relative to the project folder ("" for the journal as a whole)
    int photo = 0;         // the photo concerned, 0 when none
    std::string problem;   // what is wrong
    std::string action;    // what was done, or what the user can do
    bool repaired = false;
};

struct CheckReport {
    std::vector<CheckFinding> findings;
    std::size_t journalEntries = 0, meshVertices = 0;
    std::size_t photos = 0, photosVerified = 0, photosUnrecorded = 0, caches = 0;
    bool repair = false;
    // No damage left (notes may remain: they lose nothing).
    bool consistent() const;
    std::size_t remaining() const;  // findings of damage not repaired
};

struct CheckOptions {
    bool repair = false;
    std::optional<std::filesystem::path> from;  // with repair: a folder holding copies of lost files
    double waitSeconds = 5;                     // for the lock, when repairing
};

// Fails only when there is no project to check (no folder, a manifest that cannot be read) or a
// repair cannot start (the lock is held, the project is read-only).
Expected<CheckReport> checkProject(const std::filesystem::path& folder, const CheckOptions& options = {},
                                   const Job& job = Job::quiet());

}  // namespace relume::pipeline
