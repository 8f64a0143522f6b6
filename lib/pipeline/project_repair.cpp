#include "pipeline/project_repair.h"

#include <map>
#include <system_error>

#include "io/file_digest.h"
#include "io/image_io.h"
#include "io/mesh_io.h"
#include "io/project_file.h"
#include "io/project_lock.h"

namespace fs = std::filesystem;

namespace relume::pipeline {
namespace {

// What a missing file may be found as: its name as the user gave it, or its name in the project.
struct Wanted {
    std::string file;                 // relative to the project
    std::vector<std::string> names;   // file names to look for
    int width = 0, height = 0;        // a photo's view size; 0 for the mesh and charts
    bool mesh = false;
    std::uint64_t bytes = 0;          // a photo's size and SHA-256 at import, when recorded
    std::string sha256;
};

std::vector<Wanted> wantedFiles(const fs::path& folder, const model::Project& p) {
    std::vector<Wanted> out;
    std::error_code ec;
    const auto missing = [&](const std::string& file) { return !file.empty() && !fs::is_regular_file(folder / file, ec); };
    if (missing(p.meshFile))
        out.push_back({p.meshFile, {p.meshOriginalName, fs::path(p.meshFile).filename().string()}, 0, 0, true});
    for (const auto& photo : p.photos)
        if (missing(photo.file)) {
            const auto& camera = p.views.at(static_cast<std::size_t>(photo.view)).camera;
            out.push_back({photo.file, {photo.originalName, fs::path(photo.file).filename().string()}, camera.width,
                           camera.height, false, photo.bytes, photo.sha256});
        }
    for (const auto& v : p.views)
        if (v.color && missing(v.color->chartFile))
            out.push_back({v.color->chartFile, {fs::path(v.color->chartFile).filename().string()}, 0, 0, false});
    return out;
}

// Whether `candidate` may stand for `w`; the reason when not.
std::string refusal(const Wanted& w, const fs::path& candidate) {
    if (w.mesh) {
        auto loaded = io::loadMesh(candidate);
        return loaded ? "" : loaded.error().message;
    }
    if (w.width == 0) return "";
    if (!w.sha256.empty()) {  // the very bytes imported, nothing less
        std::error_code ec;
        if (fs::file_size(candidate, ec) != w.bytes) return "its size is not the one recorded at import";
        auto digest = io::digestFile(candidate);
        if (!digest) return digest.error().message;
        if (digest->sha256 != w.sha256) return "its SHA-256 is not the one recorded at import";
        return "";
    }
    auto image = io::loadLinearImage(candidate);
    if (!image) return image.error().message;
    if (image->rgb.cols != w.width || image->rgb.rows != w.height)
        return "it is " + std::to_string(image->rgb.cols) + "×" + std::to_string(image->rgb.rows) + ", the view's photos are " +
               std::to_string(w.width) + "×" + std::to_string(w.height);
    return "";
}

}  // namespace

Expected<MissingFiles> findMissingFiles(const fs::path& folder) {
    auto project = io::loadProject(folder, true);
    if (!project) return std::unexpected(project.error());
    MissingFiles out;
    for (const auto& w : wantedFiles(folder, *project)) {
        out.files.push_back(w.file);
        out.mesh = out.mesh || w.mesh;
    }
    return out;
}

Expected<RestoreReport> restoreMissingFiles(const fs::path& folder, const fs::path& searchFolder) {
    std::error_code ec;
    if (!fs::is_directory(searchFolder, ec))
        return fail(ErrorCode::NotFound, searchFolder.string() + " is not a folder: choose the folder that holds the missing files");
    auto lock = io::ProjectLock::acquire(folder, "restore missing files", 5);
    if (!lock) return std::unexpected(lock.error());
    auto project = io::loadProject(folder);
    if (!project) return std::unexpected(project.error());
    // Every file under the search folder by name (the first found wins; a project's own trash is skipped).
    std::map<std::string, std::vector<fs::path>> byName;
    for (auto it = fs::recursive_directory_iterator(searchFolder, fs::directory_options::skip_permission_denied, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        if (it->is_regular_file(ec)) byName[it->path().filename().string()].push_back(it->path());
    RestoreReport report;
    for (const auto& w : wantedFiles(folder, *project)) {
        bool done = false;
        for (const auto& name : w.names) {
            for (const auto& candidate : byName[name]) {
                if (const std::string why = refusal(w, candidate); !why.empty()) {
                    report.notes.push_back(candidate.string() + " not taken for " + w.file + ": " + why);
                    continue;
                }
                const fs::path target = folder / w.file, temporary = target.string() + ".restoring";
                fs::create_directories(target.parent_path(), ec);
                fs::copy_file(candidate, temporary, fs::copy_options::overwrite_existing, ec);
                if (!ec) fs::rename(temporary, target, ec);
                if (ec) {
                    fs::remove(temporary, ec);
                    return fail(ErrorCode::WriteFailed, "cannot copy " + candidate.string() + " to " + target.string() + ": " +
                                                            ec.message());
                }
                report.restored.push_back(w.file);
                done = true;
                break;
            }
            if (done) break;
        }
        if (!done) report.stillMissing.push_back(w.file);
    }
    return report;
}

}  // namespace relume::pipeline
