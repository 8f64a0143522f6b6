#include "io/project_lock.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "io/atomic_file.h"
#include "io/project_file.h"

namespace relume::io {
namespace fs = std::filesystem;

struct ProjectLock::Shared {
    int fd = -1;
    bool held = false;  // the flock is ours (else the file is someone else's to write)
    std::optional<LockHolder> tookOverFrom;
    ~Shared() {
        if (fd < 0) return;
        // A clean end clears the holder (a killed process leaves it, for tookOverFrom); closing
        // the descriptor releases the flock.
        if (held && ::ftruncate(fd, 0) != 0) {
            // Not cleared: the next holder overwrites it, and the holder it names is gone.
        }
        ::close(fd);
    }
};

namespace {

// The locks this process holds, by canonical project folder: a second session of the process
// shares the first's (flock would refuse it: locks belong to open file descriptions).
std::mutex& registryMutex() {
    static std::mutex m;
    return m;
}
std::map<std::string, std::weak_ptr<ProjectLock::Shared>>& registry() {
    static std::map<std::string, std::weak_ptr<ProjectLock::Shared>> r;
    return r;
}

std::string localTimeNow() {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%S", &tm);
    return text;
}

std::string hostName() {
    char name[256] = {};
    if (::gethostname(name, sizeof name - 1) != 0) return "";
    return name;
}

std::optional<LockHolder> parseHolder(const std::string& text) {
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return std::nullopt;
    LockHolder h;
    try {
        h.pid = j.value("pid", 0L);
        h.command = j.value("command", "");
        h.host = j.value("host", "");
        h.since = j.value("since", "");
    } catch (const nlohmann::json::exception&) {
        return std::nullopt;  // not a holder this Relume wrote
    }
    return h;
}

bool processGone(const LockHolder& h) {
    return h.pid > 0 && h.pid != ::getpid() && h.host == hostName() && ::kill(static_cast<pid_t>(h.pid), 0) != 0 &&
           errno == ESRCH;
}

std::string describe(const LockHolder& h) {
    std::string s = "\"" + (h.command.empty() ? std::string("relume") : h.command) + "\" (pid " + std::to_string(h.pid);
    if (!h.host.empty()) s += " on " + h.host;
    if (!h.since.empty()) s += ", since " + h.since;
    return s + ")";
}

}  // namespace

std::optional<LockHolder> ProjectLock::readHolder(const fs::path& projectFolder) {
    auto text = readFile(projectFolder / kLockName);
    if (!text) return std::nullopt;
    return parseHolder(*text);
}

Expected<ProjectLock> ProjectLock::acquire(const fs::path& projectFolder, const std::string& command,
                                           double waitSeconds) {
    std::error_code ec;
    const std::string key = fs::weakly_canonical(fs::absolute(projectFolder), ec).string();
    std::lock_guard guard(registryMutex());
    if (auto held = registry()[key].lock()) return ProjectLock(held);

    const fs::path path = projectFolder / kLockName;
    const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0)
        return fail(ErrorCode::ReadOnly, "cannot lock " + projectFolder.string() + " for writing (" + path.string() + ": " +
                    std::strerror(errno) + "); is the project folder writable?");
    auto shared = std::make_shared<Shared>();
    shared->fd = fd;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::max(0.0, waitSeconds));
    while (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (errno != EWOULDBLOCK && errno != EINTR)
            return fail("cannot lock " + projectFolder.string() + " for writing (" + std::strerror(errno) + ")");
        if (std::chrono::steady_clock::now() >= deadline) {
            const auto holder = readHolder(projectFolder);
            return fail(ErrorCode::Busy, projectFolder.string() + " is being changed by " +
                        (holder ? describe(*holder) : std::string("another process")) +
                        "; wait until it has finished (or stop it) and run the command again");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    shared->held = true;
    // Ours now. A holder still named in the file ended without clearing it (killed): say so.
    if (auto previous = readHolder(projectFolder); previous && processGone(*previous)) shared->tookOverFrom = previous;
    const std::string record = nlohmann::json{{"pid", static_cast<long>(::getpid())},
                                              {"command", command},
                                              {"host", hostName()},
                                              {"since", localTimeNow()}}
                                   .dump() +
                               "\n";
    // Written in place (the lock lives on this inode, so no atomic rename): truncate, write, sync.
    if (::ftruncate(fd, 0) != 0 || ::pwrite(fd, record.data(), record.size(), 0) != static_cast<ssize_t>(record.size()))
        return fail("cannot write the lock file " + path.string() + " (" + std::strerror(errno) + ")");
    ::fsync(fd);
    registry()[key] = shared;
    return ProjectLock(shared);
}

const std::optional<LockHolder>& ProjectLock::tookOverFrom() const { return m_shared->tookOverFrom; }

}  // namespace relume::io
