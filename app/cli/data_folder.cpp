// Where `relume demo` and `relume bench` find their sample data (cli_common.h, docs/packaging.md).
#include <cstdlib>

#include "base/log.h"
#include "cli_common.h"

namespace relume::cli {
namespace fs = std::filesystem;

Expected<fs::path> dataFolder(const std::string& needed) {
    // Where to look, in order: $RELUME_DATA, then <prefix>/share/relume/data beside the binary
    // (/usr/bin/relume finds /usr/share/relume/data; the build tree has the same layout).
    std::vector<std::pair<fs::path, std::string>> tried;
    std::error_code ec;
    if (const char* env = std::getenv("RELUME_DATA"); env && *env) {
        if (fs::exists(fs::path(env) / needed, ec)) return fs::path(env);
        tried.emplace_back(env, "$RELUME_DATA");
    }
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const fs::path installed = exe.parent_path().parent_path() / "share" / "relume" / "data";
        if (fs::exists(installed / needed, ec)) {
            if (!tried.empty())
                log::warning("RELUME_DATA (" + tried.front().first.string() + ") has no " + needed + "; using " +
                             installed.string());
            return installed;
        }
        tried.emplace_back(installed, "beside the binary");
    }
    std::string looked;
    for (const auto& [folder, why] : tried)
        looked += (looked.empty() ? "" : ", ") + (folder / needed).string() + " (" + why + ")";
    return fail(ErrorCode::NotFound,
                "sample data missing: " + needed + " is not in the data folder; looked for " + looked +
                    ". Reinstall the relume package, or set RELUME_DATA to a folder that has it (the "
                    "source tree's data/ has the demo's sample; benchmarks need the larger shared data set)");
}

}  // namespace relume::cli
