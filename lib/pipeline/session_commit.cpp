// Session: the one commit path (apply, save atomically, journal, publish, or roll back), undo,
// redo, the trash, events and snapshots.
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <set>

#include "io/atomic_file.h"
#include "io/journal.h"
#include "io/project_file.h"
#include "pipeline/session.h"
#include "samples/sample_cache.h"

namespace relume::pipeline {
namespace fs = std::filesystem;

namespace {

// Crash testing (docs/testing.md "Crash anywhere"): with RELUME_CRASH_AT naming one of these
// points, the process ends there at once, as a kill -9 landing at that instant would end it, so
// that a test can reach each narrow window of a commit every time instead of by chance.
void crashPoint(const char* point) {
    static const char* wanted = std::getenv("RELUME_CRASH_AT");
    if (wanted && std::strcmp(wanted, point) == 0) std::_Exit(86);
}

// Moves done so far, undone in reverse when a later step fails.
class MoveLog {
public:
    explicit MoveLog(fs::path folder) : m_folder(std::move(folder)) {}
    Status move(const std::string& from, const std::string& to) {
        std::error_code ec;
        fs::create_directories((m_folder / to).parent_path(), ec);
        fs::rename(m_folder / from, m_folder / to, ec);
        if (ec)
            return fail(ErrorCode::WriteFailed, from + ": cannot be moved to " + to + " (" + ec.message() + ")",
                        {-1, "", (m_folder / from).string()});
        m_done.push_back({from, to});
        return {};
    }
    void rollBack() {
        std::error_code ec;
        for (auto it = m_done.rbegin(); it != m_done.rend(); ++it) fs::rename(m_folder / it->to, m_folder / it->from, ec);
        m_done.clear();
    }
    const std::vector<io::FileMove>& done() const { return m_done; }

private:
    fs::path m_folder;
    std::vector<io::FileMove> m_done;
};

}  // namespace

// What a failed change had begun to record: its history file and trash folder, and the history
// and trash folders themselves when that left them empty (a first change made them).
void Session::removeRecord(std::int64_t seq) const {
    std::error_code ec;
    fs::remove(m_folder / io::historyFile(seq), ec);
    fs::remove_all(m_folder / io::trashFolder(seq), ec);
    fs::remove(m_folder / "history", ec);  // only when empty
    fs::remove(m_folder / "trash", ec);
}

namespace {

// project.json's bytes now; empty when there is none yet.
std::string currentManifest(const fs::path& folder) {
    auto text = io::readFile(folder / io::kManifestName);
    return text ? std::move(*text) : std::string();
}

}  // namespace

Session::Session() : m_snapshots(std::make_shared<Snapshots>()) {}

Session::~Session() {
    // The board's last model goes to the graveyard now, unless a reader still holds the board
    // (then it is released without a delete when that reader lets go: its context's objects go
    // with the context).
    m_snapshots.reset();
    if (m_graveyard) m_graveyard->collect();
}

int Session::subscribe(EventHandler handler) {
    m_handlers.emplace_back(m_nextHandler, std::move(handler));
    return m_nextHandler++;
}

void Session::unsubscribe(int id) {
    std::erase_if(m_handlers, [&](const auto& h) { return h.first == id; });
}

void Session::publish(const Event& e) const {
    for (const auto& h : m_handlers) h.second(e);
}

void Session::notify(Severity severity, std::string text, ErrorSubject subject) const {
    publish(Notice{severity, std::move(text), std::move(subject)});
}

Job Session::withProgressEvents(const Job& job) const {
    if (m_handlers.empty()) return job;
    const bool cancellable = job.cancellable();
    return job.alsoReporting([this, cancellable](double f, const std::string& stage) {
        publish(Progress{stage, f, cancellable});
    });
}

Status Session::commit(model::Project after, Change change) {
    std::error_code ec;
    const auto removeAdded = [&] {
        for (const auto& a : change.added) fs::remove(m_folder / a, ec);
    };
    if (!writable()) {
        removeAdded();
        return fail(ErrorCode::ReadOnly, m_folder.string() + " was opened for reading; open it for writing to change it",
                    {-1, "", m_folder.string()});
    }
    // While candidates are scored (scoreWithModel) the saved model stays the one of record.
    if (m_modelOfRecord) after.settings = *m_modelOfRecord;
    if (m_batch) return commitInBatch(std::move(after), std::move(change));
    const std::string beforeText = currentManifest(m_folder);
    const std::string afterText = io::manifestText(after);
    io::JournalEntry entry;
    entry.seq = nextSeq();
    entry.time = io::utcNow();
    entry.kind = change.derived ? io::JournalKind::Derived : io::JournalKind::Command;
    entry.command = change.command;
    entry.summary = change.summary;
    entry.args = change.args;
    entry.added = change.added;
    entry.beforeHash = io::manifestHash(beforeText);
    entry.afterHash = io::manifestHash(afterText);
    if (!change.derived && !beforeText.empty()) {
        entry.beforeFile = io::historyFile(entry.seq);
        fs::create_directories((m_folder / entry.beforeFile).parent_path(), ec);
        if (auto st = io::writeFileAtomic(m_folder / entry.beforeFile, beforeText); !st) {
            removeAdded();
            removeRecord(entry.seq);
            return st;
        }
    }
    MoveLog moves(m_folder);
    const auto rollBack = [&] {
        moves.rollBack();
        removeAdded();
        removeRecord(entry.seq);
        io::removePending(m_folder);
    };
    // The record that lets a writer take the change back should this process die before the
    // journal entry, the commit point, is appended (recoverInterruptedChange).
    io::PendingChange pending{entry.seq, change.command, beforeText, {}, change.added};
    for (const auto& file : change.removed)
        if (fs::exists(m_folder / file, ec)) pending.moves.push_back({file, io::trashFolder(entry.seq) + "/" + file});
    if (auto st = io::writePending(m_folder, pending); !st) {
        rollBack();
        return st;
    }
    crashPoint("pending-written");
    for (const auto& m : pending.moves) {
        if (auto st = moves.move(m.from, m.to); !st) {
            rollBack();
            return st;
        }
        crashPoint("file-moved");
    }
    entry.moves = moves.done();
    if (auto st = io::writeFileAtomic(m_folder / io::kManifestName, afterText); !st) {
        rollBack();
        return st;
    }
    crashPoint("manifest-saved");
    if (auto st = io::appendJournal(m_folder, entry); !st) {
        if (auto restored = io::writeFileAtomic(m_folder / io::kManifestName, beforeText); !restored)
            return fail(ErrorCode::WriteFailed, st.error().message + ", and project.json could not be restored (" +
                                                    restored.error().message + "); the next command that opens the "
                                                    "project takes the change back");
        rollBack();
        return st;
    }
    crashPoint("journal-appended");
    io::removePending(m_folder);
    m_journal.push_back(entry);
    const std::uint64_t version = m_snapshots->publishProject(after);  // the saved project: the model of record
    adoptSaved(std::move(after));
    for (const auto& e : change.events) publish(e);
    publish(ProjectCommitted{version, entry.command, entry.seq});
    return {};
}

void Session::adoptSaved(model::Project saved) {
    if (m_modelOfRecord) saved.settings.model = m_project.settings.model;  // still scoring with it
    m_project = std::move(saved);
}

Status Session::commitInBatch(model::Project after, Change change) {
    std::error_code ec;
    const auto removeAdded = [&] {
        for (const auto& a : change.added) fs::remove(m_folder / a, ec);
    };
    MoveLog moves(m_folder);
    // The batch's pending record grows with each change, before its files move.
    for (const auto& file : change.removed)
        if (fs::exists(m_folder / file, ec)) m_batch->pending.moves.push_back({file, io::trashFolder(m_batch->entry.seq) + "/" + file});
    m_batch->pending.added.insert(m_batch->pending.added.end(), change.added.begin(), change.added.end());
    if (auto st = io::writePending(m_folder, m_batch->pending); !st) {
        removeAdded();
        return st;
    }
    for (const auto& file : change.removed) {
        if (!fs::exists(m_folder / file, ec)) continue;  // already gone (a photo whose file was lost)
        if (auto st = moves.move(file, io::trashFolder(m_batch->entry.seq) + "/" + file); !st) {
            moves.rollBack();
            removeAdded();
            return st;
        }
    }
    if (auto st = io::writeFileAtomic(m_folder / io::kManifestName, io::manifestText(after)); !st) {
        moves.rollBack();
        removeAdded();
        return st;
    }
    crashPoint("batch-change-saved");
    auto& entry = m_batch->entry;
    entry.moves.insert(entry.moves.end(), moves.done().begin(), moves.done().end());
    entry.added.insert(entry.added.end(), change.added.begin(), change.added.end());
    m_batch->events.insert(m_batch->events.end(), change.events.begin(), change.events.end());
    if (++m_batch->commits == 1) {
        m_batch->innerCommand = change.command;
        m_batch->innerSummary = change.summary;
        m_batch->innerArgs = change.args;
    }
    adoptSaved(std::move(after));
    return {};
}

void Session::rollBackBatch(const Batch& batch) {
    std::error_code ec;
    for (auto it = batch.entry.moves.rbegin(); it != batch.entry.moves.rend(); ++it)
        fs::rename(m_folder / it->to, m_folder / it->from, ec);
    for (const auto& a : batch.entry.added) fs::remove(m_folder / a, ec);
    if (batch.beforeText.empty()) fs::remove(m_folder / io::kManifestName, ec);
    else (void)io::writeFileAtomic(m_folder / io::kManifestName, batch.beforeText);
    removeRecord(batch.entry.seq);
    io::removePending(m_folder);
    m_project = batch.before;
    resetDerivedState();
}

Status Session::inOneEntry(const std::string& command, const std::string& summary, const nlohmann::json& args,
                           const std::function<Status()>& body) {
    if (m_batch || !writable()) return body();  // joins the outer batch; a reader's commits refuse by themselves
    Batch batch;
    batch.entry.seq = nextSeq();
    batch.entry.kind = io::JournalKind::Command;
    batch.entry.command = command;
    batch.entry.summary = summary;
    batch.entry.args = args;
    batch.beforeText = currentManifest(m_folder);
    batch.before = m_project;
    batch.entry.beforeHash = io::manifestHash(batch.beforeText);
    if (!batch.beforeText.empty()) {
        std::error_code ec;
        batch.entry.beforeFile = io::historyFile(batch.entry.seq);
        fs::create_directories((m_folder / batch.entry.beforeFile).parent_path(), ec);
        if (auto st = io::writeFileAtomic(m_folder / batch.entry.beforeFile, batch.beforeText); !st) {
            removeRecord(batch.entry.seq);
            return st;
        }
    }
    batch.pending = {batch.entry.seq, command, batch.beforeText, {}, {}};
    if (auto st = io::writePending(m_folder, batch.pending); !st) {
        removeRecord(batch.entry.seq);
        return st;
    }
    m_batch = std::move(batch);
    Status st;
    try {
        st = body();
    } catch (...) {  // a cancellation: as it was
        const Batch failed = std::move(*m_batch);
        m_batch.reset();
        rollBackBatch(failed);
        throw;
    }
    Batch done = std::move(*m_batch);
    m_batch.reset();
    if (!st) {
        rollBackBatch(done);
        return st;
    }
    const std::string afterText = currentManifest(m_folder);
    if (afterText == done.beforeText && done.entry.moves.empty() && done.entry.added.empty()) {
        removeRecord(done.entry.seq);  // nothing changed: nothing to journal or undo
        io::removePending(m_folder);
        return {};
    }
    done.entry.time = io::utcNow();
    done.entry.afterHash = io::manifestHash(afterText);
    if (done.commits == 1) {
        done.entry.command = done.innerCommand;
        done.entry.summary = done.innerSummary;
        done.entry.args = done.innerArgs;
    }
    if (auto appended = io::appendJournal(m_folder, done.entry); !appended) {
        rollBackBatch(done);
        return appended;
    }
    crashPoint("journal-appended");
    io::removePending(m_folder);
    m_journal.push_back(done.entry);
    model::Project saved = m_project;
    if (m_modelOfRecord) saved.settings = *m_modelOfRecord;
    const std::uint64_t version = m_snapshots->publishProject(saved);
    for (const auto& e : done.events) publish(e);
    publish(ProjectCommitted{version, done.entry.command, done.entry.seq});
    return {};
}

namespace {

// A path a pending record names must be one of the project's own (it is a file of the project,
// but a hostile copy could name anything).
bool insideProject(const std::string& path) {
    const fs::path p(path);
    if (path.empty() || p.is_absolute() || p.has_root_name()) return false;
    return std::none_of(p.begin(), p.end(), [](const fs::path& part) { return part == ".."; });
}

// Photo copies of an addition that died before its commit: NNNN_<name> in photos/ with an id the
// project has not given yet (ids come from next_photo_id alone, so no other file has one) and no
// photo naming it.
std::size_t removeUncommittedCopies(const fs::path& folder, const std::string& manifestText) {
    const auto j = nlohmann::json::parse(manifestText, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("photos")) return 0;
    int next = 1;
    std::set<std::string> named;
    try {
        next = j.value("next_photo_id", 1);
        for (const auto& p : j.at("photos")) {
            named.insert(fs::path(p.at("file").get<std::string>()).filename().string());
            next = std::max(next, p.at("id").get<int>() + 1);
        }
    } catch (const nlohmann::json::exception&) {
        return 0;
    }
    std::error_code ec;
    std::size_t removed = 0;
    for (auto it = fs::directory_iterator(folder / "photos", ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
        const std::string name = it->path().filename().string();
        const auto underscore = name.find('_');
        if (underscore == std::string::npos || underscore < 4 || named.count(name)) continue;
        if (name.find_first_not_of("0123456789") != underscore) continue;
        if (std::stoll(name.substr(0, std::min<std::size_t>(underscore, 9))) < next) continue;
        std::error_code removeError;
        removed += fs::remove(it->path(), removeError) ? 1 : 0;
    }
    return removed;
}

// Temporaries of atomic writes (io/atomic_file.cpp: ".<name>.tmp<pid>") a killed writer left in
// the folders only the lock's holder writes (readers also write cache/, so it is left alone).
std::size_t removeInterruptedTemporaries(const fs::path& folder) {
    std::size_t removed = 0;
    std::error_code ec;
    for (const char* sub : {".", "photos", "charts", "history", "mesh"})
        for (auto it = fs::directory_iterator(folder / sub, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
            const std::string name = it->path().filename().string();
            const auto tmp = name.rfind(".tmp");
            if (name.size() < 6 || name[0] != '.' || tmp == std::string::npos || tmp + 4 == name.size() ||
                name.find_first_not_of("0123456789", tmp + 4) != std::string::npos)
                continue;
            std::error_code removeError;
            removed += fs::remove(it->path(), removeError) ? 1 : 0;
        }
    return removed;
}

}  // namespace

Expected<std::string> Session::recoverInterruptedChange(const fs::path& folder, const std::vector<io::JournalEntry>& journal) {
    std::error_code ec;
    std::string said;
    if (auto pending = io::readPending(folder)) {
        if (!journal.empty() && journal.back().seq >= pending->seq) {
            io::removePending(folder);  // committed: only its record was left
        } else {
            // Not committed: taken back, files first (in reverse), then the manifest, then the record.
            for (auto it = pending->moves.rbegin(); it != pending->moves.rend(); ++it) {
                if (!insideProject(it->from) || !insideProject(it->to)) continue;
                if (fs::exists(folder / it->to, ec) && !fs::exists(folder / it->from, ec)) {
                    fs::create_directories((folder / it->from).parent_path(), ec);
                    fs::rename(folder / it->to, folder / it->from, ec);
                    if (ec)
                        return fail(ErrorCode::WriteFailed, "taking back an interrupted \"" + pending->command + "\": " +
                                                                it->to + " cannot be moved back to " + it->from + " (" +
                                                                ec.message() + ")");
                }
            }
            for (const auto& a : pending->added)
                if (insideProject(a)) fs::remove(folder / a, ec);
            auto current = io::readFile(folder / io::kManifestName);
            if (!pending->beforeText.empty() && (!current || *current != pending->beforeText))
                if (auto st = io::writeFileAtomic(folder / io::kManifestName, pending->beforeText); !st) return std::unexpected(st.error());
            fs::remove(folder / io::historyFile(pending->seq), ec);
            fs::remove_all(folder / io::trashFolder(pending->seq), ec);
            fs::remove(folder / "history", ec);  // only when that left them empty
            fs::remove(folder / "trash", ec);
            io::removePending(folder);
            said = "\"" + pending->command + "\" ended before it finished (killed, or the machine stopped): its change was "
                   "taken back, and the project is as it was before it";
        }
    }
    if (auto manifest = io::readFile(folder / io::kManifestName))
        if (const std::size_t n = removeUncommittedCopies(folder, *manifest); n > 0)
            said += std::string(said.empty() ? "" : "; ") + std::to_string(n) +
                    " photo cop" + (n == 1 ? "y" : "ies") + " of an addition that did not finish removed from photos/";
    if (const std::size_t n = removeInterruptedTemporaries(folder); n > 0)
        said += std::string(said.empty() ? "" : "; ") + std::to_string(n) + " temporary file(s) of an interrupted write removed";
    return said;
}

Expected<std::vector<io::JournalEntry>> Session::history() const {
    return io::readJournal(m_folder);
}

std::int64_t Session::nextUndo() const {
    const auto stacks = io::undoStacks(m_journal);
    return stacks.done.empty() ? 0 : stacks.done.back().command;
}

std::int64_t Session::nextRedo() const {
    const auto stacks = io::undoStacks(m_journal);
    return stacks.undone.empty() ? 0 : stacks.undone.back().command;
}

Expected<io::JournalEntry> Session::undo() {
    if (!writable())
        return fail(ErrorCode::ReadOnly, m_folder.string() + " was opened for reading; open it for writing to undo");
    const auto stacks = io::undoStacks(m_journal);
    if (stacks.done.empty())
        return fail(ErrorCode::NothingToUndo, "nothing to undo: the journal has no command in effect");
    return revertBy(stacks.done.back().reverts, io::JournalKind::Undo, stacks.done.back().command);
}

Expected<io::JournalEntry> Session::redo() {
    if (!writable())
        return fail(ErrorCode::ReadOnly, m_folder.string() + " was opened for reading; open it for writing to redo");
    const auto stacks = io::undoStacks(m_journal);
    if (stacks.undone.empty())
        return fail(ErrorCode::NothingToUndo, "nothing to redo: no command was undone since the last one");
    return revertBy(stacks.undone.back().reverts, io::JournalKind::Redo, stacks.undone.back().command);
}

Expected<io::JournalEntry> Session::revertBy(std::int64_t reverts, io::JournalKind kind, std::int64_t target) {
    const auto find = [&](std::int64_t seq) {
        return std::find_if(m_journal.begin(), m_journal.end(), [&](const auto& e) { return e.seq == seq; });
    };
    if (find(reverts) == m_journal.end() || find(target) == m_journal.end())
        return fail(ErrorCode::UndoUnavailable, "the journal names entries it does not hold (#" + std::to_string(reverts) +
                                                    ", #" + std::to_string(target) + "); it was edited by hand?");
    // Copies: the journal grows below.
    return revert(io::JournalEntry(*find(reverts)), kind, io::JournalEntry(*find(target)));
}

Expected<io::JournalEntry> Session::revert(const io::JournalEntry& x, io::JournalKind kind, const io::JournalEntry& targetEntry) {
    const char* verb = kind == io::JournalKind::Undo ? "undo" : "redo";
    const std::int64_t target = targetEntry.seq;
    const std::string what = std::string(verb) + " #" + std::to_string(target) + " (" + targetEntry.command + ")";
    const std::string current = currentManifest(m_folder);
    if (io::manifestHash(current) != m_journal.back().afterHash)
        return fail(ErrorCode::UndoUnavailable,
                    "cannot " + what + ": project.json was changed outside Relume's journal since its last entry (#" +
                        std::to_string(m_journal.back().seq) + "), so restoring an earlier state would lose that change; put "
                        "the file back as it was to undo (the next change keeps the edit, and undo then goes no further back "
                        "than it)");
    // An edit outside the journal after `x` (a later entry that did not start from where the one
    // before it ended) would be lost by going back to before `x`.
    for (std::size_t i = 1; i < m_journal.size(); ++i)
        if (m_journal[i - 1].seq >= x.seq && m_journal[i].beforeHash != m_journal[i - 1].afterHash)
            return fail(ErrorCode::UndoUnavailable,
                        "cannot " + what + ": project.json was changed outside Relume's journal after it (before #" +
                            std::to_string(m_journal[i].seq) + "), and going back to before #" + std::to_string(x.seq) +
                            " would lose that change");
    std::error_code ec;
    auto beforeText = io::readFile(m_folder / x.beforeFile);
    if (x.beforeFile.empty() || !beforeText)
        return fail(ErrorCode::UndoUnavailable, "cannot " + what + ": its record of the project before it (" +
                                                    x.beforeFile + ") is missing");
    auto restored = io::projectFromJson(nlohmann::json::parse(*beforeText, nullptr, false));
    if (!restored) return fail(ErrorCode::UndoUnavailable, "cannot " + what + ": " + x.beforeFile + ": " + restored.error().message);
    // Every file it needs, where it must be, before anything moves.
    std::vector<std::string> missing;
    for (const auto& m : x.moves)
        if (!fs::exists(m_folder / m.to, ec) || fs::exists(m_folder / m.from, ec)) missing.push_back(m.to);
    for (const auto& a : x.added)
        if (!fs::exists(m_folder / a, ec)) missing.push_back(a);
    if (!missing.empty())
        return fail(ErrorCode::UndoUnavailable, "cannot " + what + ": the files it needs are gone (" + missing.front() +
                                                    (missing.size() > 1 ? " and " + std::to_string(missing.size() - 1) + " more" : "") +
                                                    "; the trash was purged?)",
                    {-1, "", (m_folder / missing.front()).string()});

    io::JournalEntry entry;
    entry.seq = nextSeq();
    entry.time = io::utcNow();
    entry.kind = kind;
    entry.command = verb;
    entry.summary = std::string(verb) + " of #" + std::to_string(target) + ": " + targetEntry.summary;
    entry.target = target;
    entry.reverts = x.seq;
    entry.beforeFile = io::historyFile(entry.seq);
    entry.beforeHash = io::manifestHash(current);
    entry.afterHash = io::manifestHash(*beforeText);
    fs::create_directories((m_folder / entry.beforeFile).parent_path(), ec);
    if (auto st = io::writeFileAtomic(m_folder / entry.beforeFile, current); !st) {
        removeRecord(entry.seq);
        return std::unexpected(st.error());
    }
    MoveLog moves(m_folder);
    const auto rollBack = [&] {
        moves.rollBack();
        removeRecord(entry.seq);
        io::removePending(m_folder);
    };
    io::PendingChange pending{entry.seq, verb, current, {}, {}};
    for (auto it = x.moves.rbegin(); it != x.moves.rend(); ++it) pending.moves.push_back({it->to, it->from});
    for (const auto& a : x.added) pending.moves.push_back({a, io::trashFolder(entry.seq) + "/" + a});
    Status st = io::writePending(m_folder, pending);
    if (st) crashPoint("pending-written");
    for (auto it = pending.moves.begin(); st && it != pending.moves.end(); ++it) {
        st = moves.move(it->from, it->to);
        if (st) crashPoint("file-moved");
    }
    if (st) st = io::writeFileAtomic(m_folder / io::kManifestName, *beforeText);
    if (st) crashPoint("manifest-saved");
    if (!st) {
        rollBack();
        return std::unexpected(st.error());
    }
    entry.moves = moves.done();
    if (auto appended = io::appendJournal(m_folder, entry); !appended) {
        (void)io::writeFileAtomic(m_folder / io::kManifestName, current);
        rollBack();
        return std::unexpected(appended.error());
    }
    crashPoint("journal-appended");
    io::removePending(m_folder);
    m_journal.push_back(entry);
    // Photos that leave the project take their cached samples along: an id given again later
    // must not find them.
    std::set<int> kept;
    for (const auto& p : restored->photos) kept.insert(p.id);
    for (const auto& p : m_project.photos)
        if (!kept.count(p.id)) fs::remove(cachePath(p), ec);
    m_project = std::move(*restored);
    resetDerivedState();
    const std::uint64_t version = m_snapshots->publishProject(m_project);
    publish(ProjectCommitted{version, verb, entry.seq});
    return entry;
}

Expected<std::size_t> Session::purgeTrash() {
    if (!writable())
        return fail(ErrorCode::ReadOnly, m_folder.string() + " was opened for reading; open it for writing to purge its trash");
    std::error_code ec;
    const fs::path trash = m_folder / "trash";
    std::size_t files = 0;
    for (auto it = fs::recursive_directory_iterator(trash, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
        files += it->is_regular_file(ec);
    fs::remove_all(trash, ec);
    if (ec) return fail(ErrorCode::WriteFailed, trash.string() + ": cannot be deleted (" + ec.message() + ")");
    return files;
}

void Session::resetDerivedState() {
    m_store = samples::SampleStore(m_mesh.vertexCount());
    m_sampleCounts.clear();
    m_momentsValid = false;
    m_borrowedIn = false;
    m_propagation = {};
    m_seen.clear();
    updateBasisFrame();
}

}  // namespace relume::pipeline
