#include "io/journal.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fcntl.h>
#include <sstream>
#include <unistd.h>

#include "io/atomic_file.h"

namespace relume::io {
namespace fs = std::filesystem;
using nlohmann::json;

const char* journalKindName(JournalKind k) {
    switch (k) {
        case JournalKind::Command: return "command";
        case JournalKind::Undo: return "undo";
        case JournalKind::Redo: return "redo";
        case JournalKind::Derived: return "derived";
    }
    return "command";
}

namespace {

std::optional<JournalKind> parseKind(const std::string& s) {
    for (auto k : {JournalKind::Command, JournalKind::Undo, JournalKind::Redo, JournalKind::Derived})
        if (s == journalKindName(k)) return k;
    return std::nullopt;
}

Expected<JournalEntry> entryFromJson(const json& j) {
    JournalEntry e;
    const auto kind = parseKind(j.at("kind").get<std::string>());
    if (!kind) return fail("unknown kind \"" + j.at("kind").get<std::string>() + "\"");
    e.kind = *kind;
    e.seq = j.at("seq").get<std::int64_t>();
    e.time = j.value("time", "");
    e.command = j.at("command").get<std::string>();
    e.summary = j.value("summary", "");
    e.args = j.value("args", json::object());
    e.target = j.value("target", std::int64_t{0});
    e.reverts = j.value("reverts", std::int64_t{0});
    e.beforeFile = j.value("before", "");
    e.beforeHash = j.value("before_hash", "");
    e.afterHash = j.at("after_hash").get<std::string>();
    for (const auto& m : j.value("moves", json::array())) e.moves.push_back({m.at("from"), m.at("to")});
    for (const auto& a : j.value("added", json::array())) e.added.push_back(a.get<std::string>());
    return e;
}

}  // namespace

json journalEntryToJson(const JournalEntry& e) {
    json moves = json::array();
    for (const auto& m : e.moves) moves.push_back({{"from", m.from}, {"to", m.to}});
    json j = {{"schema", kJournalSchema}, {"seq", e.seq},          {"time", e.time},
              {"kind", journalKindName(e.kind)},  {"command", e.command}, {"summary", e.summary},
              {"args", e.args},           {"before", e.beforeFile}, {"before_hash", e.beforeHash},
              {"after_hash", e.afterHash}, {"moves", moves},       {"added", e.added}};
    if (e.kind == JournalKind::Undo || e.kind == JournalKind::Redo) {
        j["target"] = e.target;
        j["reverts"] = e.reverts;
    }
    return j;
}

Expected<std::vector<JournalEntry>> readJournal(const fs::path& folder) {
    const fs::path path = folder / kJournalName;
    std::error_code ec;
    if (!fs::exists(path, ec)) return std::vector<JournalEntry>{};
    auto text = readFile(path);
    if (!text) return std::unexpected(text.error());
    std::vector<JournalEntry> entries;
    std::size_t start = 0, line = 0;
    while (start < text->size()) {
        ++line;
        const std::size_t end = text->find('\n', start);
        const bool torn = end == std::string::npos;  // the last line, cut by a crash while appending
        const std::string row = text->substr(start, torn ? std::string::npos : end - start);
        start = torn ? text->size() : end + 1;
        if (row.empty()) continue;
        const std::string where = path.string() + " line " + std::to_string(line) + ": ";
        json j = json::parse(row, nullptr, false);
        if (j.is_discarded() || !j.is_object()) {
            if (torn) break;
            return fail(ErrorCode::Unreadable, where + "not a JSON object; the journal is damaged", {-1, "", path.string()});
        }
        const int schema = j.value("schema", 0);
        if (schema > kJournalSchema)
            return fail(ErrorCode::NewerSchema,
                        where + "written by a newer Relume (journal schema " + std::to_string(schema) +
                            ", this version reads up to " + std::to_string(kJournalSchema) + "); update Relume to change this project",
                        {-1, "", path.string()});
        Expected<JournalEntry> e = fail("");
        try {
            e = entryFromJson(j);
        } catch (const json::exception& x) {
            e = fail(x.what());
        }
        if (!e) {
            if (torn) break;
            return fail(ErrorCode::Unreadable, where + e.error().message + "; the journal is damaged", {-1, "", path.string()});
        }
        entries.push_back(std::move(*e));
    }
    return entries;
}

Status appendJournal(const fs::path& folder, const JournalEntry& entry) {
    const fs::path path = folder / kJournalName;
    const std::string line = journalEntryToJson(entry).dump() + "\n";
    const auto failed = [&] {
        return fail(ErrorCode::WriteFailed, path.string() + ": the journal entry could not be written (disk full?)",
                    {-1, "", path.string()});
    };
    std::error_code ec;
    // A torn last line (a crash while appending) is cut off first: the new entry must start on
    // a line of its own, or it would read as damaged.
    std::uintmax_t size = fs::exists(path, ec) ? fs::file_size(path, ec) : 0;
    if (ec) return failed();
    if (size > 0) {
        auto text = readFile(path);
        if (!text) return std::unexpected(text.error());
        if (text->back() != '\n') {
            const std::size_t keep = text->rfind('\n') == std::string::npos ? 0 : text->rfind('\n') + 1;
            fs::resize_file(path, keep, ec);
            if (ec) return failed();
            size = keep;
        }
    }
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) return failed();
    std::size_t written = 0;
    while (written < line.size()) {
        const ssize_t n = ::write(fd, line.data() + written, line.size() - written);
        if (n <= 0) break;
        written += static_cast<std::size_t>(n);
    }
    const bool synced = written == line.size() && ::fsync(fd) == 0;
    ::close(fd);
    if (!synced) {
        // Not recorded: whatever reached the file goes, so that no entry appears that never happened.
        fs::resize_file(path, size, ec);
        return failed();
    }
    return {};
}

Status writePending(const fs::path& folder, const PendingChange& c) {
    nlohmann::json moves = nlohmann::json::array();
    for (const auto& m : c.moves) moves.push_back({{"from", m.from}, {"to", m.to}});
    const nlohmann::json j = {{"seq", c.seq}, {"command", c.command}, {"before", c.beforeText},
                              {"moves", moves}, {"added", c.added}};
    return writeFileAtomic(folder / kPendingName, j.dump() + "\n");
}

std::optional<PendingChange> readPending(const fs::path& folder) {
    std::error_code ec;
    if (!fs::exists(folder / kPendingName, ec)) return std::nullopt;
    auto text = readFile(folder / kPendingName);
    if (!text) return std::nullopt;
    const auto j = nlohmann::json::parse(*text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return std::nullopt;
    try {
        PendingChange c;
        c.seq = j.at("seq").get<std::int64_t>();
        c.command = j.value("command", "");
        c.beforeText = j.at("before").get<std::string>();
        for (const auto& m : j.at("moves")) c.moves.push_back({m.at("from").get<std::string>(), m.at("to").get<std::string>()});
        c.added = j.at("added").get<std::vector<std::string>>();
        return c;
    } catch (const nlohmann::json::exception&) {
        return std::nullopt;
    }
}

void removePending(const fs::path& folder) {
    std::error_code ec;
    if (fs::remove(folder / kPendingName, ec)) (void)fsyncFolder(folder);
}

std::string manifestHash(std::string_view bytes) {
    std::uint64_t h = 14695981039346656037ull;  // FNV-1a's 64-bit offset basis
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char out[17];
    std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h));
    return out;
}

std::string historyFile(std::int64_t seq) {
    char name[32];
    std::snprintf(name, sizeof name, "history/%06lld.json", static_cast<long long>(seq));
    return name;
}

std::string trashFolder(std::int64_t seq) {
    char name[32];
    std::snprintf(name, sizeof name, "trash/%06lld", static_cast<long long>(seq));
    return name;
}

std::string utcNow() {
    const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&t, &tm);
    char out[32];
    std::strftime(out, sizeof out, "%Y-%m-%dT%H:%M:%SZ", &tm);
    return out;
}

UndoStacks undoStacks(const std::vector<JournalEntry>& journal) {
    UndoStacks s;
    for (const auto& e : journal) {
        switch (e.kind) {
            case JournalKind::Command:
                s.done.push_back({e.seq, e.seq});
                s.undone.clear();
                break;
            case JournalKind::Undo:
                if (!s.done.empty() && s.done.back().command == e.target) s.done.pop_back();
                s.undone.push_back({e.target, e.seq});
                break;
            case JournalKind::Redo:
                if (!s.undone.empty() && s.undone.back().command == e.target) s.undone.pop_back();
                s.done.push_back({e.target, e.seq});
                break;
            case JournalKind::Derived: break;
        }
    }
    return s;
}

}  // namespace relume::io
