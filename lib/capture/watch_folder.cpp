#include "capture/watch_folder.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <fstream>

#include "io/image_io.h"

namespace relume::capture {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}

bool endsWith(const fs::path& file, const unsigned char* tail, std::size_t n) {
    std::ifstream in(file, std::ios::binary | std::ios::ate);
    if (!in) return false;
    const auto size = static_cast<std::size_t>(in.tellg());
    if (size < n) return false;
    std::vector<unsigned char> got(n);
    in.seekg(static_cast<std::streamoff>(size - n));
    in.read(reinterpret_cast<char*>(got.data()), static_cast<std::streamsize>(n));
    return in && std::memcmp(got.data(), tail, n) == 0;
}

}  // namespace

bool readableToEnd(const fs::path& file) {
    const std::string ext = lower(file.extension().string());
    if (ext == ".jpg" || ext == ".jpeg") {
        static const unsigned char eoi[] = {0xFF, 0xD9};
        return endsWith(file, eoi, sizeof eoi);
    }
    if (ext == ".png") {  // IEND, its empty data and fixed CRC
        static const unsigned char iend[] = {'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
        return endsWith(file, iend, sizeof iend);
    }
    return static_cast<bool>(io::loadLinearImage(file));
}

WatchFolder::WatchFolder(fs::path folder, std::set<std::string> taken, std::chrono::milliseconds stableFor)
    : m_folder(std::move(folder)), m_taken(std::move(taken)), m_stableFor(stableFor) {}

Expected<std::vector<fs::path>> WatchFolder::poll() {
    std::error_code ec;
    if (!fs::is_directory(m_folder, ec))
        return fail(ErrorCode::NotFound, m_folder.string() + ": the watch folder is gone (an unmounted card or a "
                                                             "dropped share?); the shots taken so far are in the project. "
                                                             "Bring the folder back and start watching again");
    struct Ready {
        fs::file_time_type mtime;
        fs::path path;
    };
    std::vector<Ready> ready;
    const auto now = Clock::now();
    for (const auto& e : fs::directory_iterator(m_folder, ec)) {
        const fs::path p = e.path();
        const std::string name = p.filename().string();
        if (name.starts_with('.') || !e.is_regular_file(ec) || !io::isSupportedImageExtension(p)) continue;
        if (m_taken.contains(name)) continue;
        const auto size = e.file_size(ec);
        const auto mtime = e.last_write_time(ec);
        if (ec) continue;  // vanished while listed
        auto [it, added] = m_growing.try_emplace(name, Growing{size, mtime, now});
        Growing& g = it->second;
        if (!added && (g.size != size || g.mtime != mtime)) g = {size, mtime, now};  // still being written
        if (size == 0 || now - g.stableSince < m_stableFor) continue;
        if (!readableToEnd(p)) continue;  // stable but cut short: a writer that pauses; looked at again
        ready.push_back({mtime, p});
    }
    if (ec) return fail(ErrorCode::NotFound, m_folder.string() + ": cannot list the watch folder (" + ec.message() + ")");
    std::sort(ready.begin(), ready.end(), [](const Ready& a, const Ready& b) {
        return a.mtime != b.mtime ? a.mtime < b.mtime : a.path.filename() < b.path.filename();
    });
    std::vector<fs::path> out;
    for (auto& r : ready) {
        m_growing.erase(r.path.filename().string());
        m_taken.insert(r.path.filename().string());
        out.push_back(std::move(r.path));
    }
    return out;
}

}  // namespace relume::capture
