#include "io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace relume::io {
namespace fs = std::filesystem;
namespace {

std::string errnoText() { return std::strerror(errno); }

Status writeAll(int fd, const char* data, std::size_t size, const fs::path& path) {
    while (size > 0) {
        const ssize_t n = ::write(fd, data, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            return fail("cannot write " + path.string() + ": " + errnoText());
        }
        data += n;
        size -= static_cast<std::size_t>(n);
    }
    return {};
}

void syncFolder(const fs::path& folder) {
    const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
    }
}

fs::path temporaryBeside(const fs::path& target) {
    // Appended piecewise: GCC 12 warns falsely (-Wrestrict) on a chain of string operator+.
    std::string name = ".";
    name.append(target.filename().string()).append(".tmp").append(std::to_string(::getpid()));
    return target.parent_path() / name;
}

}  // namespace

Status writeFileAtomic(const fs::path& target, std::string_view bytes) {
    const fs::path tmp = temporaryBeside(target);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0)
        return fail("cannot write " + target.string() + ": " + errnoText() +
                    " (is the folder writable and is there free space?)");
    Status st = writeAll(fd, bytes.data(), bytes.size(), target);
    if (st && ::fsync(fd) != 0) st = fail("cannot write " + target.string() + ": " + errnoText());
    ::close(fd);
    if (st && ::rename(tmp.c_str(), target.c_str()) != 0)
        st = fail("cannot replace " + target.string() + ": " + errnoText());
    if (!st) {
        ::unlink(tmp.c_str());
        return st;
    }
    syncFolder(target.parent_path());
    return {};
}

Expected<std::string> readFile(const fs::path& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) return fail(path.string() + ": file not found");
    if (fs::is_directory(path, ec)) return fail(path.string() + ": is a folder, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) return fail(path.string() + ": cannot open (" + errnoText() + ")");
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) return fail(path.string() + ": read error");
    return ss.str();
}

Status copyFileAtomic(const fs::path& from, const fs::path& to) {
    auto data = readFile(from);
    if (!data) return std::unexpected(data.error());
    return writeFileAtomic(to, *data);
}

Status fsyncFolder(const fs::path& folder) {
    const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd < 0) return fail(ErrorCode::WriteFailed, folder.string() + ": cannot open the folder (" + errnoText() + ")");
    const int rc = ::fsync(fd);
    const std::string why = rc != 0 ? errnoText() : "";
    ::close(fd);
    if (rc != 0) return fail(ErrorCode::WriteFailed, folder.string() + ": fsync failed (" + why + ")");
    return {};
}

}  // namespace relume::io
