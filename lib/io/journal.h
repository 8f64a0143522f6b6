#pragma once
// The project's journal: every change to project.json, in order, append-only (docs/project-format.md
// "Journal").
//
//   journal.jsonl         one JSON object per line (schema below), never rewritten
//   history/NNNNNN.json   project.json exactly as it was before entry NNNNNN (commands, undos, redos)
//   trash/NNNNNN/...      files that entry NNNNNN took out of the project (removed photos, undone
//                         additions), kept until purged so that the entry can be taken back
//
// An entry is a command (a user's change: "photo remove"), an undo or a redo (which take back the
// change of the entry they name in "reverts"), or derived (state the pipeline learnt, such as a
// photo that could not be read: journaled for a complete record, never undone by itself).
// Hashes are 64-bit FNV-1a of project.json's bytes (16 hex digits): an entry's "after_hash" is
// what the manifest held once it was applied, so a manifest whose hash differs from the last
// entry's was changed outside the journal.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
#include <nlohmann/json.hpp>

#include "base/error.h"

namespace relume::io {

constexpr const char* kJournalName = "journal.jsonl";
constexpr int kJournalSchema = 1;

enum class JournalKind { Command, Undo, Redo, Derived };
const char* journalKindName(JournalKind k);  // "command" | "undo" | "redo" | "derived"

struct FileMove {
    std::string from, to;  // relative to the project folder
};

struct JournalEntry {
    std::int64_t seq = 0;       // 1, 2, ... in the order applied
    std::string time;           // UTC, ISO 8601 ("2026-12-20T01:02:03Z")
    JournalKind kind = JournalKind::Command;
    std::string command;        // "photo remove", "undo", ...
    std::string summary;        // one line for `relume history`
    nlohmann::json args = nlohmann::json::object();  // what the command was given
    std::int64_t target = 0;    // undo/redo: the command entry undone or redone
    std::int64_t reverts = 0;   // undo/redo: the entry whose change is taken back
    std::string beforeFile;     // history/NNNNNN.json; empty for derived entries
    std::string beforeHash, afterHash;
    std::vector<FileMove> moves;      // files moved, within the project (to the trash or back)
    std::vector<std::string> added;   // files the command brought into the project
};

// The journal of the project folder; empty when it has none. Fails for a line from a newer
// schema (naming it), or a corrupt line other than a torn last one (a crash while appending,
// ignored: its change is then unrecorded, and undo refuses because the hashes differ).
Expected<std::vector<JournalEntry>> readJournal(const std::filesystem::path& projectFolder);
// Appends one line and syncs it to disk.
Status appendJournal(const std::filesystem::path& projectFolder, const JournalEntry& entry);
nlohmann::json journalEntryToJson(const JournalEntry& entry);

// A change under way (docs/project-format.md "Journal"): written, synced, before a change moves a
// file or replaces the manifest, and removed once its journal entry is appended, which is the
// change's commit point. A writer that opens the project and finds one whose entry the journal
// lacks takes the change back (pipeline::Session::open): its moves reversed, its added files
// removed, the manifest as it was before.
constexpr const char* kPendingName = "journal.pending";
struct PendingChange {
    std::int64_t seq = 0;               // the entry it would have been
    std::string command;                // for the message
    std::string beforeText;             // project.json's bytes before it
    std::vector<FileMove> moves;        // every move it makes (or made), in order
    std::vector<std::string> added;     // files it brings in
};
Status writePending(const std::filesystem::path& projectFolder, const PendingChange& change);
// nullopt when there is none (or it cannot be read: it is written atomically, so that is damage).
std::optional<PendingChange> readPending(const std::filesystem::path& projectFolder);
void removePending(const std::filesystem::path& projectFolder);

std::string manifestHash(std::string_view bytes);
std::string historyFile(std::int64_t seq);  // "history/000012.json"
std::string trashFolder(std::int64_t seq);  // "trash/000012"
std::string utcNow();

// What undo and redo would take back: the command entries in effect (newest last) and the ones
// undone since the last new command (newest last), each with the entry whose change a revert
// takes back (the command itself, or the redo that brought it back; for undone ones, the undo).
struct UndoStacks {
    struct Item {
        std::int64_t command = 0, reverts = 0;
    };
    std::vector<Item> done, undone;
};
UndoStacks undoStacks(const std::vector<JournalEntry>& journal);

}  // namespace relume::io
