// Edit and history commands: photo remove|role, view remove, history, undo, redo, purge. Each
// change is one journal entry (io/journal.h) that `relume undo` takes back exactly.
#include <iostream>

#include "cli_common.h"
#include "io/journal.h"
#include "pipeline/commands.h"
#include "pipeline/session.h"

namespace relume::cli {
using nlohmann::json;

namespace {

struct EditArgs {
    std::string project, view, role;
    std::vector<int> photos;
    bool json = false;
};

json entryJson(const io::JournalEntry& e) {
    json j = io::journalEntryToJson(e);
    j.erase("schema");
    return j;
}

// Prints what a command did: the journal entry it added (JSON) or its summary.
Status reportEntry(pipeline::Session& s, bool asJson, const std::string& fallback) {
    auto journal = s.history();
    if (!journal) return std::unexpected(journal.error());
    if (asJson) {
        printJson(journal->empty() ? json{{"changed", false}} : json{{"changed", true}, {"entry", entryJson(journal->back())}});
    } else {
        std::cout << (journal->empty() ? fallback : "#" + std::to_string(journal->back().seq) + " " + journal->back().summary)
                  << "\n";
    }
    return {};
}

Status runPhotoRemove(const EditArgs& a, const GlobalOptions& g) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    pipeline::RemovePhotos command;
    command.photos = a.photos;
    if (auto st = command.apply(*s); !st) return st;
    return reportEntry(*s, a.json, "nothing removed");
}

Status runPhotoRole(const EditArgs& a, const GlobalOptions& g) {
    const auto role = model::parseRole(a.role);
    if (!role) return fail(ErrorCode::InvalidArgument, "--role: use fit, control or skipped, not \"" + a.role + "\"");
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    pipeline::SetRole command;
    command.photos = a.photos;
    command.role = *role;
    if (auto st = command.apply(*s); !st) return st;
    if (command.journalSeq() == 0) {  // every photo had that role already
        if (a.json) printJson({{"changed", false}});
        else std::cout << "unchanged: the photos are " << model::roleName(*role) << " photos already\n";
        return {};
    }
    return reportEntry(*s, a.json, "");
}

Status runViewRemove(const EditArgs& a, const GlobalOptions& g) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    auto v = s->resolveView(a.view);
    if (!v) return std::unexpected(v.error());
    pipeline::RemoveView command;
    command.view = *v;
    if (auto st = command.apply(*s); !st) return st;
    return reportEntry(*s, a.json, "");
}

Status runHistory(const EditArgs& a, const GlobalOptions& g) {
    // Read only, but a journal from a newer Relume is refused here too.
    auto s = openSession(a.project, Access::Read, g);
    if (!s) return std::unexpected(s.error());
    auto journal = s->history();
    if (!journal) return std::unexpected(journal.error());
    const auto stacks = io::undoStacks(*journal);
    const auto inEffect = [&](std::int64_t seq) {
        for (const auto& d : stacks.done)
            if (d.command == seq) return true;
        return false;
    };
    if (a.json) {
        json entries = json::array();
        for (const auto& e : *journal) {
            json j = entryJson(e);
            if (e.kind == io::JournalKind::Command) j["in_effect"] = inEffect(e.seq);
            entries.push_back(j);
        }
        json undo = stacks.done.empty() ? json(nullptr) : json(stacks.done.back().command);
        json redo = stacks.undone.empty() ? json(nullptr) : json(stacks.undone.back().command);
        printJson({{"entries", entries}, {"next_undo", undo}, {"next_redo", redo}});
        return {};
    }
    if (journal->empty()) {
        std::cout << "no change recorded yet\n";
        return {};
    }
    for (const auto& e : *journal) {
        std::string mark = "  ";
        if (e.kind == io::JournalKind::Command) mark = inEffect(e.seq) ? "  " : "↶ ";
        std::cout << mark << "#" << e.seq << " " << e.time << " " << e.summary
                  << (e.kind == io::JournalKind::Derived ? " (derived)" : "") << "\n";
    }
    if (!stacks.done.empty()) std::cout << "relume undo takes back #" << stacks.done.back().command << "\n";
    if (!stacks.undone.empty()) std::cout << "relume redo reapplies #" << stacks.undone.back().command << "\n";
    return {};
}

Status runRevert(const EditArgs& a, const GlobalOptions& g, bool undo) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    auto entry = undo ? s->undo() : s->redo();
    if (!entry) return std::unexpected(entry.error());
    if (a.json) printJson(entryJson(*entry));
    else std::cout << "#" << entry->seq << " " << entry->summary << "\n";
    return {};
}

Status runPurge(const EditArgs& a, const GlobalOptions& g) {
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    auto files = s->purgeTrash();
    if (!files) return std::unexpected(files.error());
    if (a.json) printJson({{"files_deleted", *files}});
    else std::cout << "deleted " << *files << " file(s) from the trash; the changes that removed them can no longer be undone\n";
    return {};
}

}  // namespace

void addHistoryCommands(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto a = std::make_shared<EditArgs>();
    const auto addProject = [&](CLI::App* c) { c->add_option("project", a->project, "project folder")->required(); };
    const auto addJson = [&](CLI::App* c) { c->add_flag("--json", a->json, "machine-readable output"); };

    auto* photo = app.add_subcommand("photo", "remove photos, or change their role (each change can be undone)");
    photo->require_subcommand(1);
    auto* remove = photo->add_subcommand(
        "remove", "remove photos from the project: their files move to the project's trash (relume undo brings\n"
                  "them back, relume purge deletes them)");
    addProject(remove);
    remove->add_option("ids", a->photos, "photo ids (relume info lists them)")->required();
    addJson(remove);
    remove->callback([a, &g, &code] { code = runCommand([&] { return runPhotoRemove(*a, g); }); });
    auto* role = photo->add_subcommand("role", "set the photos' role: fit (enters the model), control (validates it)\n"
                                               "or skipped (kept, used for nothing)");
    addProject(role);
    role->add_option("ids", a->photos, "photo ids")->required();
    role->add_option("--role", a->role, "fit | control | skipped")->required();
    addJson(role);
    role->callback([a, &g, &code] { code = runCommand([&] { return runPhotoRole(*a, g); }); });

    auto* view = app.add_subcommand("view", "remove a view (each change can be undone)");
    view->require_subcommand(1);
    auto* viewRemove = view->add_subcommand(
        "remove", "remove a view with its photos (to the trash) and its colour chart; later views move down one index");
    addProject(viewRemove);
    viewRemove->add_option("view", a->view, "the view's name or index")->required();
    addJson(viewRemove);
    viewRemove->callback([a, &g, &code] { code = runCommand([&] { return runViewRemove(*a, g); }); });

    auto* history = app.add_subcommand("history", "list the project's journal: every change, oldest first; ↶ marks\n"
                                                  "commands undone");
    addProject(history);
    addJson(history);
    history->callback([a, &g, &code] { code = runCommand([&] { return runHistory(*a, g); }); });

    auto* undo = app.add_subcommand("undo", "take back the newest command in effect: project.json and the photo files\n"
                                            "as they were before it");
    addProject(undo);
    addJson(undo);
    undo->callback([a, &g, &code] { code = runCommand([&] { return runRevert(*a, g, true); }); });
    auto* redo = app.add_subcommand("redo", "reapply the newest command undone (until another command is made)");
    addProject(redo);
    addJson(redo);
    redo->callback([a, &g, &code] { code = runCommand([&] { return runRevert(*a, g, false); }); });

    auto* purge = app.add_subcommand("purge", "delete the project's trash (removed photos, undone additions): frees\n"
                                              "the space, and the changes that need them can no longer be undone");
    addProject(purge);
    addJson(purge);
    purge->callback([a, &g, &code] { code = runCommand([&] { return runPurge(*a, g); }); });
}

}  // namespace relume::cli
