// The one commit path, the journal and undo/redo (session.h "Changes"): every command is taken
// back exactly (project.json byte for byte, the photo files as they were), a command that fails
// half way leaves no journal entry and the project as it was, and undo refuses cleanly when it
// cannot be exact. Plus the events and snapshots a client sees.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "io/camera_json.h"
#include "io/journal.h"
#include "io/project_file.h"
#include "pipeline/commands.h"
#include "pipeline/session.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;

namespace {

struct Fixture {
    test::TempDir dir{"relume-history"};
    test::SphereAcquisition files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, 6, 2, false);
    model::Camera view = *io::readCameraFile(files.camera);
    pipeline::LightSource lp{std::nullopt, files.lights};

    // A project with a view, 6 fit and 2 control photos.
    pipeline::Session project(const std::string& name = "p.relume") {
        auto s = pipeline::Session::create(dir / name, files.mesh);
        EXPECT_TRUE(s) << s.error().message;
        EXPECT_TRUE(s->addView(view, "front"));
        EXPECT_TRUE(s->addPhotos(0, files.fitPhotos, lp, model::PhotoRole::Fit));
        EXPECT_TRUE(s->addPhotos(0, files.controlPhotos, lp, model::PhotoRole::Control));
        return std::move(*s);
    }
};

// The project as a user sees it: every file but the journal's own record and the cache.
test::Snapshot projectState(const fs::path& folder) {
    test::Snapshot s = test::snapshot(folder);
    std::erase_if(s, [](const auto& e) {
        const std::string& k = e.first;
        return k.rfind("journal.jsonl", 0) == 0 || k.rfind("history", 0) == 0 || k.rfind("trash", 0) == 0 ||
               k.rfind("cache", 0) == 0 || k == "project.lock";
    });
    return s;
}

std::string manifest(const pipeline::Session& s) { return test::readText(s.folder() / "project.json"); }

// Runs `command` (which must change the project), then checks that undo restores project.json
// byte for byte and every photo file, that redo restores the state after it, and that the
// in-memory project follows.
void expectUndoRestores(pipeline::Session& s, const std::string& name, const std::function<Status()>& command) {
    SCOPED_TRACE(name);
    const std::string before = manifest(s);
    const auto beforeFiles = projectState(s.folder());
    auto st = command();
    ASSERT_TRUE(st) << st.error().message;
    const std::string after = manifest(s);
    const auto afterFiles = projectState(s.folder());
    ASSERT_NE(after, before) << "the command changed nothing";
    auto journal = s.history();
    ASSERT_TRUE(journal);
    EXPECT_EQ(journal->back().command, name);
    EXPECT_EQ(journal->back().afterHash, io::manifestHash(after));

    auto undone = s.undo();
    ASSERT_TRUE(undone) << undone.error().message;
    EXPECT_EQ(undone->kind, io::JournalKind::Undo);
    EXPECT_EQ(manifest(s), before);
    EXPECT_EQ(projectState(s.folder()), beforeFiles);
    EXPECT_EQ(io::manifestText(s.project()), before);  // the live project too

    auto redone = s.redo();
    ASSERT_TRUE(redone) << redone.error().message;
    EXPECT_EQ(manifest(s), after);
    EXPECT_EQ(projectState(s.folder()), afterFiles);
    EXPECT_EQ(io::manifestText(s.project()), after);
}

}  // namespace

TEST(SessionHistory, EveryCommandIsUndoneAndRedoneExactly) {
    Fixture f;
    auto s = f.project();
    const int firstFit = s.project().photos.front().id;
    const int control = s.project().photos.back().id;
    expectUndoRestores(s, "photo role", [&] { return s.setRole({firstFit}, model::PhotoRole::Skipped); });
    expectUndoRestores(s, "light set", [&] { return s.setLight(firstFit, {0.1, 0.2, 0.97}); });
    expectUndoRestores(s, "light clear", [&] { return s.clearLight(firstFit); });
    expectUndoRestores(s, "sphere", [&] { return s.setSpheres(0, {model::SphereOutline::circle({50, 40}, 10)}); });
    expectUndoRestores(s, "lights", [&] {
        auto r = s.detectLights(0, true);
        return r ? Status{} : Status(std::unexpected(r.error()));
    });
    expectUndoRestores(s, "lights import", [&] {
        auto r = s.importLp(0, f.files.lights);
        return r ? Status{} : Status(std::unexpected(r.error()));
    });
    model::Camera moved = f.view;
    moved.t.x() += 0.01;
    expectUndoRestores(s, "view camera", [&] { return s.setCamera(0, moved, "aligned"); });
    expectUndoRestores(s, "view add", [&] {
        auto r = s.addView(f.view, "side");
        return r ? Status{} : Status(std::unexpected(r.error()));
    });
    expectUndoRestores(s, "photo add", [&] {
        auto r = s.addPhotos(0, {f.files.fitPhotos[0]}, {Eigen::Vector3d(0.3, 0.2, 0.9), std::nullopt}, model::PhotoRole::Skipped);
        return r ? Status{} : Status(std::unexpected(r.error()));
    });
    expectUndoRestores(s, "photo remove", [&] { return s.removePhotos({firstFit, control}); });
    expectUndoRestores(s, "view remove", [&] { return s.removeView(0); });
    expectUndoRestores(s, "model", [&] { return s.setModel(model::ReflectanceModel::Hsh2); });
    model::PropagationSettings off = s.project().settings.propagation;
    off.enabled = !off.enabled;
    expectUndoRestores(s, "propagation", [&] { return s.setPropagation(off); });
}

TEST(SessionHistory, UndoWalksBackThroughSeveralCommandsAndANewCommandEndsRedo) {
    Fixture f;
    auto s = f.project();
    const std::string start = manifest(s);
    const int a = s.project().photos[0].id, b = s.project().photos[1].id;
    ASSERT_TRUE(s.setRole({a}, model::PhotoRole::Control));
    const std::string afterRole = manifest(s);
    ASSERT_TRUE(s.removePhotos({b}));
    ASSERT_TRUE(s.undo());
    EXPECT_EQ(manifest(s), afterRole);
    ASSERT_TRUE(s.undo());
    EXPECT_EQ(manifest(s), start);
    ASSERT_TRUE(s.redo());
    EXPECT_EQ(manifest(s), afterRole);
    // A new command: the undone removal can no longer be redone.
    ASSERT_TRUE(s.setLight(a, {0, 0, 1}));
    auto redo = s.redo();
    ASSERT_FALSE(redo);
    EXPECT_EQ(redo.error().code, ErrorCode::NothingToUndo);
    ASSERT_TRUE(s.undo());
    EXPECT_EQ(manifest(s), afterRole);
    // Reopened, the journal says the same.
    auto reopened = pipeline::Session::open(s.folder());
    ASSERT_TRUE(reopened);
    ASSERT_TRUE(reopened->undo());
    EXPECT_EQ(manifest(*reopened), start);
}

TEST(SessionHistory, AFailedCommandLeavesNoEntryAndTheProjectAsItWas) {
    Fixture f;
    auto s = f.project();
    const int id = s.project().photos.front().id;
    auto entries = s.history()->size();
    const auto before = test::snapshot(s.folder());
    // Refused before anything: an unknown photo, an unknown view.
    auto unknown = s.removePhotos({id, 999});
    ASSERT_FALSE(unknown);
    EXPECT_EQ(unknown.error().code, ErrorCode::NotFound);
    EXPECT_EQ(unknown.error().subject.photo, 999);
    EXPECT_FALSE(s.setRole({999}, model::PhotoRole::Control));
    EXPECT_FALSE(s.removeView(3));
    EXPECT_EQ(test::snapshot(s.folder()), before);

    // Half way: the photo is in the trash and project.json saved when the journal cannot take the
    // entry. Everything goes back.
    fs::rename(s.folder() / "journal.jsonl", f.dir / "journal.kept");
    fs::create_directory(s.folder() / "journal.jsonl");  // appending to it fails
    const auto blocked = test::snapshot(s.folder());
    auto removed = s.removePhotos({id});
    ASSERT_FALSE(removed);
    EXPECT_EQ(removed.error().code, ErrorCode::WriteFailed);
    EXPECT_EQ(test::snapshot(s.folder()), blocked);
    EXPECT_TRUE(s.project().findPhoto(id));
    auto added = s.addPhotos(0, {f.files.fitPhotos[0]}, f.lp, model::PhotoRole::Fit);
    ASSERT_FALSE(added);
    EXPECT_EQ(test::snapshot(s.folder()), blocked);
    fs::remove(s.folder() / "journal.jsonl");
    fs::rename(f.dir / "journal.kept", s.folder() / "journal.jsonl");
    EXPECT_EQ(test::snapshot(s.folder()), before);
    EXPECT_EQ(s.history()->size(), entries);
}

TEST(SessionHistory, UndoRefusesWhatItCannotRestoreAndChangesNothing) {
    Fixture f;
    {
        auto fresh = pipeline::Session::create(f.dir / "empty.relume", f.files.mesh);
        ASSERT_TRUE(fresh);
        const auto before = test::snapshot(fresh->folder());
        auto nothing = fresh->undo();
        ASSERT_FALSE(nothing);
        EXPECT_EQ(nothing.error().code, ErrorCode::NothingToUndo);
        EXPECT_NE(nothing.error().message.find("nothing to undo"), std::string::npos);
        EXPECT_EQ(test::snapshot(fresh->folder()), before);
    }
    auto s = f.project();
    const int id = s.project().photos.front().id;
    ASSERT_TRUE(s.removePhotos({id}));
    // The trash purged: the removed photo cannot come back.
    auto purged = s.purgeTrash();
    ASSERT_TRUE(purged);
    EXPECT_EQ(*purged, 1u);
    const auto before = test::snapshot(s.folder());
    auto gone = s.undo();
    ASSERT_FALSE(gone);
    EXPECT_EQ(gone.error().code, ErrorCode::UndoUnavailable);
    EXPECT_NE(gone.error().message.find("purged"), std::string::npos) << gone.error().message;
    EXPECT_EQ(test::snapshot(s.folder()), before);

    // project.json changed by hand since the last entry: restoring would lose that change.
    ASSERT_TRUE(s.setRole({s.project().photos.front().id}, model::PhotoRole::Control));
    test::writeText(s.folder() / "project.json", manifest(s) + " ");
    const auto edited = test::snapshot(s.folder());
    auto outside = s.undo();
    ASSERT_FALSE(outside);
    EXPECT_EQ(outside.error().code, ErrorCode::UndoUnavailable);
    EXPECT_NE(outside.error().message.find("changed outside"), std::string::npos) << outside.error().message;
    EXPECT_EQ(test::snapshot(s.folder()), edited);
}

TEST(SessionHistory, AJournalFromANewerRelumeIsRefused) {
    Fixture f;
    fs::path folder;
    {
        auto s = f.project();
        folder = s.folder();
    }
    std::ofstream(folder / "journal.jsonl", std::ios::app)
        << R"({"schema":99,"seq":9,"kind":"command","command":"future","after_hash":"0"})" << "\n";
    const auto before = test::snapshot(folder);
    auto w = pipeline::Session::open(folder);
    ASSERT_FALSE(w);
    EXPECT_EQ(w.error().code, ErrorCode::NewerSchema);
    EXPECT_NE(w.error().message.find("newer Relume"), std::string::npos) << w.error().message;
    auto r = pipeline::Session::open(folder, {.write = false});
    ASSERT_TRUE(r);  // reading the project still works; its history does not
    EXPECT_FALSE(r->history());
    EXPECT_EQ(test::snapshot(folder), before);
}

TEST(SessionHistory, DerivedStateIsJournaledButNotUndone) {
    Fixture f;
    auto s = f.project();
    const int id = s.project().photos.front().id;
    ASSERT_TRUE(s.setRole({id}, model::PhotoRole::Control));
    ASSERT_TRUE(s.fit());  // learns the photos' projected states: a derived entry
    auto journal = s.history();
    ASSERT_TRUE(journal);
    EXPECT_EQ(journal->back().kind, io::JournalKind::Derived);
    EXPECT_EQ(journal->back().command, "photo status");
    auto undone = s.undo();  // takes back the role, not the derived entry
    ASSERT_TRUE(undone);
    EXPECT_EQ(undone->summary.find("undo of"), 0u);
    EXPECT_EQ(s.project().findPhoto(id)->role, model::PhotoRole::Fit);
}

TEST(SessionEvents, CommandsPublishTheirEventsThenTheCommitInOrder) {
    Fixture f;
    auto created = pipeline::Session::create(f.dir / "e.relume", f.files.mesh);
    ASSERT_TRUE(created);
    auto& s = *created;
    std::vector<std::string> names;
    std::vector<pipeline::Event> events;
    s.subscribe([&](const pipeline::Event& e) {
        if (std::holds_alternative<pipeline::Progress>(e)) return;
        names.push_back(pipeline::eventName(e));
        events.push_back(e);
    });
    const auto board = s.snapshots();
    const auto v0 = board->project()->version;
    ASSERT_TRUE(s.addView(f.view, "front"));
    auto added = s.addPhotos(0, f.files.fitPhotos, f.lp, model::PhotoRole::Fit);
    ASSERT_TRUE(added);
    ASSERT_TRUE(s.fit());
    const std::vector<std::string> expected = {"view-added", "committed", "photos-added", "light", "light", "light", "light",
                                               "light", "light", "committed"};
    ASSERT_GE(names.size(), expected.size());
    EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + expected.size()), expected);
    const auto& photos = std::get<pipeline::PhotosAdded>(events[2]);
    EXPECT_EQ(photos.photos, added->ids);
    // The fit: the photos' states (derived, committed), the samples, the model.
    EXPECT_EQ(names.back(), "model");
    const auto& refit = std::get<pipeline::ModelRefitted>(events.back());
    EXPECT_EQ(refit.version, 1u);
    EXPECT_GT(refit.fitted, 100u);
    EXPECT_EQ(std::count(names.begin(), names.end(), "photo-status"), 6);
    EXPECT_EQ(std::count(names.begin(), names.end(), "samples"), 1);
    // Snapshots: one project version per commit, the model the fit made.
    EXPECT_EQ(board->project()->version, v0 + 3);
    EXPECT_EQ(board->project()->project.photos.size(), 6u);
    ASSERT_TRUE(board->model());
    EXPECT_EQ(board->model()->fit.vertexCount(), s.mesh().vertexCount());
    EXPECT_EQ(board->model()->fit.count(fit::VertexState::Fitted), refit.fitted);
    // A snapshot taken earlier never changes.
    const auto held = board->project();
    ASSERT_TRUE(s.removePhotos({added->ids[0]}));
    EXPECT_EQ(held->project.photos.size(), 6u);
    EXPECT_EQ(board->project()->project.photos.size(), 5u);
    EXPECT_EQ(names.back(), "committed");
}

TEST(SessionEvents, NoticesCarryWhatTheyConcernInsteadOfTheLog) {
    Fixture f;
    auto s = f.project();
    std::vector<pipeline::Notice> notices;
    s.subscribe([&](const pipeline::Event& e) {
        if (const auto* n = std::get_if<pipeline::Notice>(&e)) notices.push_back(*n);
    });
    // A photo file that became unreadable: skipped with a notice naming it.
    const model::Photo p = s.project().photos.front();  // a copy: the project changes under a reference
    test::writeText(s.photoPath(p), "not an image");
    ASSERT_TRUE(s.fit());
    ASSERT_FALSE(notices.empty());
    EXPECT_EQ(notices.front().severity, pipeline::Severity::Warning);
    EXPECT_EQ(notices.front().subject.photo, p.id);
    EXPECT_NE(notices.front().text.find("skipped"), std::string::npos);
}

TEST(SessionCommands, AnUndoStackOfCommandObjectsTakesEachBackInTurn) {
    Fixture f;
    auto s = f.project();
    const std::string start = manifest(s);
    pipeline::SetRole role;
    role.photos = {s.project().photos[0].id};
    role.role = model::PhotoRole::Control;
    pipeline::RemovePhotos remove;
    remove.photos = {s.project().photos[1].id};
    ASSERT_TRUE(role.apply(s));
    const std::string afterRole = manifest(s);
    ASSERT_TRUE(remove.apply(s));
    EXPECT_GT(remove.journalSeq(), role.journalSeq());
    EXPECT_EQ(remove.text(), "Remove photo " + std::to_string(remove.photos[0]));
    // Out of turn: refused, nothing changes.
    const auto before = test::snapshot(s.folder());
    auto early = role.undo(s);
    ASSERT_FALSE(early);
    EXPECT_EQ(early.error().code, ErrorCode::UndoUnavailable);
    EXPECT_EQ(test::snapshot(s.folder()), before);
    // In turn, as a GUI's undo stack calls them.
    ASSERT_TRUE(remove.undo(s));
    EXPECT_EQ(manifest(s), afterRole);
    ASSERT_TRUE(role.undo(s));
    EXPECT_EQ(manifest(s), start);
    ASSERT_TRUE(role.redo(s));
    EXPECT_EQ(manifest(s), afterRole);
    ASSERT_TRUE(remove.redo(s));
    EXPECT_FALSE(s.project().findPhoto(remove.photos[0]));
    // A command that changes nothing has no entry, and undoing it changes nothing.
    pipeline::SetRole same = role;
    ASSERT_TRUE(same.apply(s));
    EXPECT_EQ(same.journalSeq(), 0);
    const std::string now = manifest(s);
    EXPECT_TRUE(same.undo(s));
    EXPECT_EQ(manifest(s), now);
}

TEST(SessionHistory, APhotoGivenAgainAfterAnUndoneAdditionIsProjectedAfresh) {
    Fixture f;
    auto s = f.project();
    // Two different photos under one name, as uncompressed TIFF: the same size in bytes, so that only the
    // deletion of the undone photo's cached samples keeps the second from being read as the first.
    const fs::path first = f.dir / "a" / "shot.tif", second = f.dir / "b" / "shot.tif";
    const std::vector<int> uncompressed = {cv::IMWRITE_TIFF_COMPRESSION, 1};
    fs::create_directories(first.parent_path());
    fs::create_directories(second.parent_path());
    ASSERT_TRUE(cv::imwrite(first.string(), cv::imread(f.files.controlPhotos[0].string()), uncompressed));
    ASSERT_TRUE(cv::imwrite(second.string(), cv::imread(f.files.controlPhotos[1].string()), uncompressed));
    ASSERT_EQ(fs::file_size(first), fs::file_size(second));
    const pipeline::LightSource light{Eigen::Vector3d(0.2, 0.3, 0.93), std::nullopt};
    auto added = s.addPhotos(0, {first}, light, model::PhotoRole::Fit);
    ASSERT_TRUE(added);
    pipeline::FitSummary fitted;
    ASSERT_TRUE(s.fit(Job::quiet(), &fitted));  // projects and caches it
    EXPECT_EQ(fitted.photosUsed, 7u);
    ASSERT_TRUE(s.undo());  // passes over the derived photo states: takes back the addition
    ASSERT_FALSE(s.project().findPhoto(added->ids[0]));
    auto again = s.addPhotos(0, {second}, light, model::PhotoRole::Fit);
    ASSERT_TRUE(again);
    ASSERT_EQ(again->ids[0], added->ids[0]);  // the same id and file name in the project
    pipeline::FitSummary refitted;
    ASSERT_TRUE(s.fit(Job::quiet(), &refitted));
    EXPECT_EQ(refitted.photosProjected, 1u) << "the new photo is projected, not read from the undone one's cache";
}

TEST(SessionHistory, APhotoWhoseFileIsGoneCanStillBeRemovedAndRestored) {
    Fixture f;
    auto s = f.project();
    const model::Photo p = s.project().photos.front();
    fs::remove(s.photoPath(p));
    const std::string before = manifest(s);
    ASSERT_TRUE(s.removePhotos({p.id}));
    EXPECT_FALSE(s.project().findPhoto(p.id));
    ASSERT_TRUE(s.undo());
    EXPECT_EQ(manifest(s), before);
}

TEST(SessionHistory, AnEditOutsideTheJournalIsNeverUndoneSilently) {
    Fixture f;
    auto s = f.project();
    const int a = s.project().photos[0].id, b = s.project().photos[1].id;
    ASSERT_TRUE(s.setRole({a}, model::PhotoRole::Control));
    // By hand, between two commands: the next command starts from the edited file.
    test::writeText(s.folder() / "project.json", manifest(s) + " ");
    ASSERT_TRUE(s.setRole({b}, model::PhotoRole::Control));
    ASSERT_TRUE(s.undo());  // back to the edited file: the edit stays
    EXPECT_EQ(manifest(s).back(), ' ');
    const auto before = test::snapshot(s.folder());
    auto past = s.undo();  // further back would drop the edit: refused
    ASSERT_FALSE(past);
    EXPECT_EQ(past.error().code, ErrorCode::UndoUnavailable);
    EXPECT_NE(past.error().message.find("changed outside"), std::string::npos) << past.error().message;
    EXPECT_EQ(test::snapshot(s.folder()), before);
}
