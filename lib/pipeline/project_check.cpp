#include "pipeline/project_check.h"

#include <algorithm>
#include <map>
#include <set>
#include <system_error>

#include "io/atomic_file.h"
#include "io/file_digest.h"
#include "io/journal.h"
#include "io/mesh_io.h"
#include "io/project_file.h"
#include "io/project_lock.h"
#include "pipeline/project_repair.h"
#include "pipeline/session.h"
#include "samples/sample_cache.h"

namespace fs = std::filesystem;

namespace relume::pipeline {

bool CheckReport::consistent() const { return remaining() == 0; }

std::size_t CheckReport::remaining() const {
    return static_cast<std::size_t>(std::count_if(findings.begin(), findings.end(), [](const CheckFinding& f) {
        return f.severity == CheckFinding::Severity::Damage && !f.repaired;
    }));
}

namespace {

using Level = CheckFinding::Severity;

std::string bytesText(std::uint64_t bytes) { return std::to_string(bytes) + " bytes"; }

// Where a damaged file is kept while (and if) its copy is brought back.
fs::path asideOf(const std::string& file) { return fs::path("trash") / "damaged" / file; }

// A change whose process died before its commit: the next writer takes it back.
std::optional<io::PendingChange> interrupted(const fs::path& folder) {
    auto pending = io::readPending(folder);
    if (!pending) return std::nullopt;
    auto journal = io::readJournal(folder);
    if (journal && !journal->empty() && journal->back().seq >= pending->seq) return std::nullopt;  // committed
    return pending;
}

void checkJournal(const fs::path& folder, CheckReport& report, bool pending) {
    auto journal = io::readJournal(folder);
    if (!journal) {
        report.findings.push_back({Level::Damage, "journal", io::kJournalName, 0, journal.error().message,
                                   "commands that change the project refuse to run until it reads; keep a copy and "
                                   "ask for help rather than editing it"});
        return;
    }
    report.journalEntries = journal->size();
    if (journal->empty()) return;
    std::error_code ec;
    for (const auto& e : *journal)
        if (!e.beforeFile.empty() && !fs::is_regular_file(folder / e.beforeFile, ec))
            report.findings.push_back({Level::Note, "journal", e.beforeFile, 0,
                                       "entry " + std::to_string(e.seq) + " (" + e.command + ") has lost its record of "
                                       "the project before it",
                                       "that entry cannot be undone; nothing else depends on it"});
    auto manifest = io::readFile(folder / io::kManifestName);
    if (manifest && io::manifestHash(*manifest) != journal->back().afterHash && !pending)
        report.findings.push_back({Level::Note, "journal", io::kManifestName, 0,
                                   "the manifest was changed outside Relume after entry " +
                                       std::to_string(journal->back().seq) + " (by hand, or copied over)",
                                   "the project opens as it is; undo stops at that change"});
}

// Photos whose bytes are not those imported (or missing), for a restore; the others checked.
struct PhotoCheck {
    std::vector<std::pair<int, io::FileDigest>> unrecorded;  // digests to record
    std::vector<std::size_t> damaged;                         // findings of damaged photos
};

PhotoCheck checkPhotos(const fs::path& folder, const model::Project& p, const std::optional<io::PendingChange>& pending,
                       CheckReport& report, const Job& job) {
    PhotoCheck out;
    std::error_code ec;
    // Where an interrupted change moved a file, to be put back by the next writer.
    std::map<std::string, std::string> movedTo;
    if (pending)
        for (const auto& m : pending->moves)
            if (fs::exists(folder / m.to, ec)) movedTo[m.from] = m.to;
    report.photos = p.photos.size();
    for (std::size_t i = 0; i < p.photos.size(); ++i) {
        job.checkCancelled();
        const auto& photo = p.photos[i];
        job.report(0.1 + 0.8 * i / std::max<std::size_t>(1, p.photos.size()), "checking photo " + std::to_string(photo.id));
        if (!fs::is_regular_file(folder / photo.file, ec) && movedTo.count(photo.file)) {
            report.findings.push_back({Level::Note, "photo", photo.file, photo.id,
                                       "moved to " + movedTo[photo.file] + " by the interrupted change",
                                       "put back by the next command that changes the project (or --repair)"});
            continue;
        }
        if (!fs::is_regular_file(folder / photo.file, ec)) {
            report.findings.push_back({Level::Damage, "photo", photo.file, photo.id, "missing",
                                       "bring it back with --repair --from FOLDER (a folder holding a copy), or remove "
                                       "the photo (relume photo remove)"});
            continue;
        }
        auto digest = io::digestFile(folder / photo.file);
        if (!digest) {
            report.findings.push_back({Level::Damage, "photo", photo.file, photo.id, digest.error().message,
                                       "check the file's permissions and the disk"});
            continue;
        }
        if (photo.sha256.empty()) {
            ++report.photosUnrecorded;
            out.unrecorded.push_back({photo.id, *digest});
            report.findings.push_back({Level::Note, "photo", photo.file, photo.id,
                                       "no size and SHA-256 recorded (imported by an older Relume), so damage cannot be told",
                                       "--repair records them as the file is now"});
            continue;
        }
        if (digest->bytes != photo.bytes || digest->sha256 != photo.sha256) {
            out.damaged.push_back(report.findings.size());
            report.findings.push_back(
                {Level::Damage, "photo", photo.file, photo.id,
                 "damaged: " + bytesText(digest->bytes) + (digest->bytes == photo.bytes ? "" : " (imported: " + bytesText(photo.bytes) + ")") +
                     ", its SHA-256 is not the one recorded at import",
                 "bring the original back with --repair --from FOLDER, or remove the photo (relume photo remove)"});
            continue;
        }
        ++report.photosVerified;
    }
    for (const auto& v : p.views)
        if (v.color && !v.color->chartFile.empty() && !fs::is_regular_file(folder / v.color->chartFile, ec))
            report.findings.push_back({Level::Damage, "chart", v.color->chartFile, 0,
                                       "view \"" + v.name + "\": the colour chart photo is missing",
                                       "the correction stands; bring the photo back with --repair --from FOLDER to "
                                       "calibrate again"});
    // Files in photos/ that no photo names: a crash's leftover, or a file put there by hand.
    std::set<fs::path> named;
    for (const auto& photo : p.photos) named.insert(fs::path(photo.file).lexically_normal());
    for (auto it = fs::directory_iterator(folder / "photos", ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
        const fs::path relative = fs::path("photos") / it->path().filename();
        if (!named.count(relative))
            report.findings.push_back({Level::Note, "photo", relative.string(), 0, "not part of the project (no photo names it)",
                                       "the next command that changes the project removes a crash's leftover copy "
                                       "or temporary; any other file: add it with relume add-photo, or delete it"});
    }
    return out;
}

// Caches that must go: damaged, of another format, or of no photo of the project.
std::vector<std::size_t> checkCaches(const fs::path& folder, const model::Project& p, std::size_t vertices,
                                     CheckReport& report) {
    std::vector<std::size_t> spoiled;
    std::set<int> ids;
    for (const auto& photo : p.photos) ids.insert(photo.id);
    std::error_code ec;
    const fs::path samples = io::cacheFolder(folder) / "samples";
    std::vector<fs::path> files;
    for (auto it = fs::directory_iterator(samples, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
        files.push_back(it->path());
    std::sort(files.begin(), files.end());
    for (const auto& file : files) {
        ++report.caches;
        const std::string relative = fs::relative(file, folder, ec).string();
        const std::string name = file.filename().string();
        int named = 0;
        if (name.rfind("photo_", 0) == 0 && file.extension() == ".bin") {
            try {
                named = std::stoi(name.substr(6));
            } catch (const std::exception&) {
                named = 0;
            }
        }
        std::string problem;
        if (named <= 0) problem = "not a sample cache of this project";
        else if (!ids.count(named)) problem = "foreign: the project has no photo " + std::to_string(named);
        else if (auto inspected = samples::inspectSampleCache(file, vertices); !inspected)
            problem = inspected.error().message;
        else if (*inspected != named)
            problem = "foreign: it holds the samples of photo " + std::to_string(*inspected);
        if (problem.empty()) continue;
        spoiled.push_back(report.findings.size());
        report.findings.push_back({Level::Note, "cache", relative, named > 0 ? named : 0, problem,
                                   "never read: the next fit projects the photo again (--repair removes it now)"});
    }
    return spoiled;
}

// Damaged photos moved aside, then every missing file looked for in `from`; a damaged photo
// whose copy was not found goes back where it was (its bytes are better than none).
Status restoreFrom(const fs::path& folder, const fs::path& from, CheckReport& report, const std::vector<std::size_t>& damaged) {
    std::error_code ec;
    std::set<std::string> aside;
    for (std::size_t i : damaged) {
        const auto& f = report.findings[i];
        const fs::path target = folder / asideOf(f.file);
        fs::create_directories(target.parent_path(), ec);
        fs::rename(folder / f.file, target, ec);
        if (ec) return fail(ErrorCode::WriteFailed, "cannot move " + f.file + " aside to " + target.string() + ": " + ec.message());
        aside.insert(f.file);
    }
    auto restored = restoreMissingFiles(folder, from);
    std::set<std::string> back;
    if (restored) back.insert(restored->restored.begin(), restored->restored.end());
    for (const auto& file : aside)
        if (!back.count(file)) fs::rename(folder / asideOf(file), folder / file, ec);  // no copy found: as it was
    if (!restored) return std::unexpected(restored.error());
    for (auto& f : report.findings) {
        if (f.severity != Level::Damage || !back.count(f.file)) continue;
        f.repaired = true;
        f.action = "restored from " + from.string();
        if (aside.count(f.file)) f.action += "; the damaged file is kept as " + asideOf(f.file).string();
    }
    for (const auto& note : restored->notes) report.findings.push_back({Level::Note, "restore", "", 0, note, "not taken"});
    return {};
}

}  // namespace

Expected<CheckReport> checkProject(const fs::path& folder, const CheckOptions& options, const Job& job) {
    auto project = io::loadProject(folder, !options.repair);
    if (!project) return std::unexpected(project.error());
    CheckReport report;
    report.repair = options.repair;
    std::optional<io::ProjectLock> lock;
    if (options.repair) {
        if (options.from && !fs::is_directory(*options.from))
            return fail(ErrorCode::NotFound, "--from " + options.from->string() + " is not a folder: name the folder that "
                                             "holds copies of the lost files");
        auto taken = io::ProjectLock::acquire(folder, "check --repair", options.waitSeconds);
        if (!taken) return std::unexpected(taken.error());
        lock.emplace(std::move(*taken));
        auto journal = io::readJournal(folder);
        if (journal) {  // an unreadable journal is reported below; its writer's change cannot be judged
            auto recovered = Session::recoverInterruptedChange(folder, *journal);
            if (!recovered) return std::unexpected(recovered.error());
            if (!recovered->empty())
                report.findings.push_back({Level::Note, "journal", io::kPendingName, 0, "a change that did not finish", *recovered, true});
        }
        project = io::loadProject(folder);  // the latest, with the lock held
        if (!project) return std::unexpected(project.error());
    } else if (auto holder = io::ProjectLock::readHolder(folder); holder && holder->pid > 0) {
        // Only a note: a live writer may be between two changes, and what it wrote is whole.
        report.findings.push_back({Level::Note, "lock", io::kLockName, 0,
                                   "names \"" + holder->command + "\" (pid " + std::to_string(holder->pid) +
                                       (holder->since.empty() ? "" : ", since " + holder->since) +
                                       "): still running, or ended without finishing",
                                   "a command still running may change the project while it is checked; the lock of "
                                   "one that ended is taken over by the next command"});
    }

    const auto pending = options.repair ? std::nullopt : interrupted(folder);
    if (pending)
        report.findings.push_back({Level::Note, "journal", io::kPendingName, 0,
                                   "\"" + pending->command + "\" ended before it finished (killed, or the machine "
                                   "stopped); its change is not committed",
                                   "the next command that changes the project (or --repair) takes it back"});
    job.report(0, "checking the journal");
    checkJournal(folder, report, pending.has_value());
    auto mesh = io::loadMesh(folder / project->meshFile);
    if (!mesh)
        report.findings.push_back({Level::Damage, "mesh", project->meshFile, 0, mesh.error().message,
                                   "bring the mesh back with --repair --from FOLDER (the project cannot open without it)"});
    else
        report.meshVertices = mesh->mesh.vertexCount();
    PhotoCheck photos = checkPhotos(folder, *project, pending, report, job);
    const std::vector<std::size_t> spoiled =
        mesh ? checkCaches(folder, *project, mesh->mesh.vertexCount(), report) : std::vector<std::size_t>{};
    job.report(0.9, "repairing");
    if (!options.repair) return report;

    std::error_code ec;
    for (std::size_t i : spoiled) {
        auto& f = report.findings[i];
        if (fs::remove(folder / f.file, ec) && !ec) {
            f.repaired = true;
            f.action = "removed; the next fit projects the photo again";
        }
    }
    if (options.from) {
        if (auto st = restoreFrom(folder, *options.from, report, photos.damaged); !st)
            return std::unexpected(st.error());
        if (!mesh) {  // restored? then the caches can be looked at too
            mesh = io::loadMesh(folder / project->meshFile);
            if (mesh) report.meshVertices = mesh->mesh.vertexCount();
        }
    }
    if (!photos.unrecorded.empty() && mesh) {
        OpenOptions open;
        open.command = "check --repair";
        auto session = Session::open(folder, open);  // shares this process's lock
        if (!session) return std::unexpected(session.error());
        if (auto st = session->recordPhotoDigests(photos.unrecorded); !st) return std::unexpected(st.error());
        for (auto& f : report.findings)
            if (f.area == "photo" && f.photo > 0 &&
                std::any_of(photos.unrecorded.begin(), photos.unrecorded.end(), [&](const auto& u) { return u.first == f.photo; })) {
                f.repaired = true;
                f.action = "recorded as the file is now";
            }
    }
    job.report(1, "checked");
    return report;
}

}  // namespace relume::pipeline
