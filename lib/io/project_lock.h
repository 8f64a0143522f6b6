#pragma once
// One writer at a time (docs/project-format.md "Files"). A command that changes a project holds an exclusive
// lock on PROJECT/project.lock (flock(2): the kernel releases it when the process ends, killed or
// not, so a lock left by a dead process is simply free again) and writes who holds it into the
// file (pid, command, host, start time), so that a second writer can say who has the project.
// Readers take no lock: the manifest is replaced atomically, so they see the old or the new
// project, never half of a change. Sessions of one process share one lock (a process is one
// writer); it is released when the last of them ends.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "base/error.h"

namespace relume::io {

struct LockHolder {
    long pid = 0;
    std::string command, host, since;  // since: local time, ISO 8601
};

class ProjectLock {
public:
    // Takes the project's lock, waiting up to waitSeconds while another process holds it, then
    // refuses, naming the holder. command: what the holder is doing, for that message.
    static Expected<ProjectLock> acquire(const std::filesystem::path& projectFolder, const std::string& command,
                                         double waitSeconds);

    // The holder the lock file names (the last writer when the lock is free); nullopt when there
    // is no lock file or it cannot be read.
    static std::optional<LockHolder> readHolder(const std::filesystem::path& projectFolder);

    // When the lock file named another process that is gone: the one whose lock was taken over.
    const std::optional<LockHolder>& tookOverFrom() const;

    struct Shared;  // the open lock file, shared by the process's sessions (project_lock.cpp)

private:
    explicit ProjectLock(std::shared_ptr<Shared> shared) : m_shared(std::move(shared)) {}
    std::shared_ptr<Shared> m_shared;
};

}  // namespace relume::io
