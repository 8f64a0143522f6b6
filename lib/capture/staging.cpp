#include "capture/staging.h"

#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>

namespace relume::capture {
namespace fs = std::filesystem;
namespace {

constexpr const char* kPartial = ".partial";

std::string errnoText() { return std::strerror(errno); }

// incoming/<time>_v<view>_<name>: the time orders recovery, the view says where the shot goes.
fs::path stagedPath(const fs::path& project, int view, const std::string& name) {
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%020lld", static_cast<long long>(std::chrono::nanoseconds(now).count()));
    return incomingFolder(project) / (std::string(stamp) + "_v" + std::to_string(view) + "_" + name);
}

std::uint64_t freeBytes(const fs::path& folder) {
    struct statvfs s{};
    if (::statvfs(folder.c_str(), &s) != 0) return UINT64_MAX;  // unknown: the write itself will tell
    return static_cast<std::uint64_t>(s.f_bavail) * s.f_frsize;
}

Status checkRoom(const fs::path& folder, std::uint64_t bytes, const std::string& what) {
    const std::uint64_t free = freeBytes(folder);
    if (free >= bytes + kDiskReserveBytes) return {};
    return fail(ErrorCode::DiskFull,
                "the disk holding the project has " + std::to_string(free >> 20) + " MB free, too little for " + what +
                    " (" + std::to_string(bytes >> 20) + " MB and a reserve of " +
                    std::to_string(kDiskReserveBytes >> 20) + " MB): free space on it, then shoot again; the shot stays "
                    "where it is");
}

struct OpenPartial {
    fs::path partial, final;
    int fd = -1;
};

Expected<OpenPartial> openPartial(const fs::path& project, int view, const std::string& name) {
    std::error_code ec;
    fs::create_directories(incomingFolder(project), ec);
    if (ec) return fail(ErrorCode::WriteFailed, incomingFolder(project).string() + ": cannot create the folder (" + ec.message() + ")");
    OpenPartial o;
    o.final = stagedPath(project, view, name);
    o.partial = o.final;
    o.partial += kPartial;
    o.fd = ::open(o.partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (o.fd < 0) return fail(ErrorCode::WriteFailed, o.partial.string() + ": cannot create (" + errnoText() + ")");
    return o;
}

// Size check, fsync, rename, fsync of the folder: the staged file is then complete and durable.
Expected<StagedFile> finish(OpenPartial& o, std::uint64_t expected, const std::string& source, int view,
                            const std::string& name, std::chrono::steady_clock::time_point started) {
    std::error_code ec;
    const auto discard = [&] {
        if (o.fd >= 0) ::close(o.fd);
        fs::remove(o.partial, ec);
    };
    struct stat st{};
    if (::fstat(o.fd, &st) != 0) {
        discard();
        return fail(ErrorCode::WriteFailed, o.partial.string() + ": " + errnoText());
    }
    const auto written = static_cast<std::uint64_t>(st.st_size);
    if (written != expected || written == 0) {
        discard();
        return fail(ErrorCode::Unreadable, source + ": the download is " + std::to_string(written) + " bytes but the file is " +
                                               std::to_string(expected) + " bytes; it was not kept (the shot is still "
                                               "on the camera where it keeps one)");
    }
    if (::fsync(o.fd) != 0) {
        const std::string why = errnoText();
        discard();
        return fail(errno == ENOSPC ? ErrorCode::DiskFull : ErrorCode::WriteFailed, o.partial.string() + ": " + why);
    }
    ::close(o.fd);
    o.fd = -1;
    fs::rename(o.partial, o.final, ec);
    if (ec) {
        fs::remove(o.partial, ec);
        return fail(ErrorCode::WriteFailed, o.final.string() + ": " + ec.message());
    }
    if (auto s = io::fsyncFolder(o.final.parent_path()); !s) return std::unexpected(s.error());
    StagedFile f;
    f.path = o.final;
    f.view = view;
    f.originalName = name;
    f.bytes = written;
    f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    return f;
}

}  // namespace

fs::path incomingFolder(const fs::path& project) { return project / "incoming"; }

Expected<StagedFile> downloadToProject(Camera& camera, const CameraFile& file, const fs::path& project, int view) {
    const auto started = std::chrono::steady_clock::now();
    auto size = camera.fileSize(file);
    if (!size) return std::unexpected(size.error());
    if (*size == 0)
        return fail(ErrorCode::Unreadable, file.path() + ": the camera announced an empty file (0 bytes); nothing was kept");
    if (auto room = checkRoom(project, *size, file.name); !room) return std::unexpected(room.error());
    auto o = openPartial(project, view, file.name);
    if (!o) return std::unexpected(o.error());
    if (auto got = camera.download(file, o->fd); !got) {
        // Whose fault: the driver reports a failed write to the file like a failed read from the
        // camera. One more byte written tells the disk's state before the partial file goes.
        const bool diskRefuses = ::write(o->fd, "", 1) != 1;
        const int why = errno;
        ::close(o->fd);
        std::error_code ec;
        fs::remove(o->partial, ec);
        if (diskRefuses && (why == ENOSPC || why == EDQUOT || freeBytes(project) < kDiskReserveBytes / 4))
            return fail(ErrorCode::DiskFull, "the disk holding the project filled up while " + file.name +
                                                 " was downloading; free space on it, then shoot again (the shot stays "
                                                 "on the camera)");
        if (diskRefuses)
            return fail(ErrorCode::WriteFailed, "the disk holding the project refused " + file.name + " (" +
                                                    std::strerror(why) + "); the shot stays on the camera");
        return std::unexpected(got.error());
    }
    return finish(*o, *size, file.path(), view, file.name, started);
}

Expected<StagedFile> copyToProject(const fs::path& source, const fs::path& project, int view) {
    const auto started = std::chrono::steady_clock::now();
    const int in = ::open(source.c_str(), O_RDONLY | O_CLOEXEC);
    if (in < 0) return fail(ErrorCode::Unreadable, source.string() + ": cannot open (" + errnoText() + ")");
    struct stat st{};
    if (::fstat(in, &st) != 0) {
        const std::string why = errnoText();
        ::close(in);
        return fail(ErrorCode::Unreadable, source.string() + ": " + why);
    }
    const auto size = static_cast<std::uint64_t>(st.st_size);
    if (auto room = checkRoom(project, size, source.filename().string()); !room) {
        ::close(in);
        return std::unexpected(room.error());
    }
    auto o = openPartial(project, view, source.filename().string());
    if (!o) {
        ::close(in);
        return std::unexpected(o.error());
    }
    std::vector<char> buffer(1 << 20);
    for (;;) {
        const ssize_t n = ::read(in, buffer.data(), buffer.size());
        if (n == 0) break;
        const ssize_t written = n < 0 ? -1 : ::write(o->fd, buffer.data(), static_cast<std::size_t>(n));
        if (written != n) {
            // A short write sets no errno: on a local disk it means the disk is full.
            const int saved = written >= 0 ? ENOSPC : errno;
            ::close(in);
            ::close(o->fd);
            std::error_code ec;
            fs::remove(o->partial, ec);
            if (saved == ENOSPC)
                return fail(ErrorCode::DiskFull, "the disk holding the project filled up while copying " + source.string() +
                                                     "; free space on it (the file stays in the watch folder)");
            return fail(ErrorCode::WriteFailed, source.string() + ": copy failed (" + std::strerror(saved) + ")");
        }
    }
    ::close(in);
    return finish(*o, size, source.string(), view, source.filename().string(), started);
}

Recovery recoverIncoming(const fs::path& project) {
    Recovery r;
    std::error_code ec;
    std::vector<fs::path> complete;
    for (const auto& e : fs::directory_iterator(incomingFolder(project), ec)) {
        const fs::path p = e.path();
        if (!e.is_regular_file(ec)) continue;
        if (p.extension() == kPartial) {
            r.partialsRemoved.push_back(p.filename().string());
            fs::remove(p, ec);
        } else {
            complete.push_back(p);
        }
    }
    std::sort(complete.begin(), complete.end());  // the time stamp leads the name
    for (const auto& p : complete) {
        const std::string n = p.filename().string();
        const auto a = n.find("_v"), b = a == std::string::npos ? a : n.find('_', a + 2);
        if (b == std::string::npos) continue;  // not ours
        StagedFile f;
        f.path = p;
        f.view = std::atoi(n.substr(a + 2, b - a - 2).c_str());
        f.originalName = n.substr(b + 1);
        f.bytes = fs::file_size(p, ec);
        r.complete.push_back(f);
    }
    return r;
}

}  // namespace relume::capture
