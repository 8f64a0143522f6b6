// The threading contract of session.h: one worker owns the Session and ingests photos one by one
// (add, refit) while two other threads read its snapshots and receive its events through queues.
// Events must arrive complete and in order, snapshots must be whole and never move backwards.
// Built as its own executable so that the ThreadSanitizer preset (`scripts/run-tsan`) can run it
// without instrumenting every test.
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "io/camera_json.h"
#include "pipeline/session.h"
#include "support/test_support.h"

using namespace relume;
namespace fs = std::filesystem;

namespace {

constexpr int kPhotos = 20;

// What a reader thread saw.
struct Seen {
    std::vector<std::uint64_t> projectVersions, modelVersions;  // from events
    std::vector<std::size_t> photoCounts;                       // from PhotosAdded
    std::size_t snapshotReads = 0;
    std::string problem;                                        // empty: all consistent
};

// Drains `queue` until it closes, checking each event against the snapshots it can read.
void readWhileIngesting(pipeline::EventQueue& queue, std::shared_ptr<const pipeline::Snapshots> board,
                        std::size_t vertices, Seen& seen) {
    std::uint64_t lastProject = 0, lastModel = 0;
    std::size_t photos = 0;
    for (;;) {
        auto e = queue.pop(std::chrono::milliseconds(50));
        // Snapshots read between events: whole, and never older than what was seen.
        const auto project = board->project();
        const auto model = board->model();
        ++seen.snapshotReads;
        if (project && project->version < lastProject) seen.problem = "the project snapshot went backwards";
        if (model && model->fit.vertexCount() != vertices) seen.problem = "a model snapshot is not whole";
        if (model && model->version < lastModel) seen.problem = "the model snapshot went backwards";
        if (project && project->project.photos.size() < photos) seen.problem = "a snapshot lost photos";
        if (!e) {
            if (queue.drained()) return;  // closed, and every event read (a timeout may precede the last ones)
            continue;
        }
        if (const auto* c = std::get_if<pipeline::ProjectCommitted>(&*e)) {
            if (c->version <= lastProject) seen.problem = "project versions out of order";
            lastProject = c->version;
            seen.projectVersions.push_back(c->version);
        } else if (const auto* m = std::get_if<pipeline::ModelRefitted>(&*e)) {
            if (m->version != lastModel + 1) seen.problem = "a model version is missing";
            lastModel = m->version;
            seen.modelVersions.push_back(m->version);
        } else if (const auto* a = std::get_if<pipeline::PhotosAdded>(&*e)) {
            photos += a->photos.size();
            seen.photoCounts.push_back(photos);
        }
    }
}

}  // namespace

TEST(SessionThreads, AWorkerIngestsWhileTwoThreadsReadSnapshotsAndEvents) {
    test::TempDir dir{"relume-threads"};
    const auto files = test::writeSphereAcquisition(dir.path(), 3, 96, 80, kPhotos, 0, false);
    const model::Camera camera = *io::readCameraFile(files.camera);
    auto created = pipeline::Session::create(dir / "t.relume", files.mesh);
    ASSERT_TRUE(created) << created.error().message;
    ASSERT_TRUE(created->addView(camera, "front"));
    const std::size_t vertices = created->mesh().vertexCount();

    pipeline::EventQueue queues[2];
    Seen seen[2];
    std::shared_ptr<const pipeline::Snapshots> board = created->snapshots();
    for (auto& q : queues) created->subscribe([&q](const pipeline::Event& e) { q.push(e); });
    std::thread readers[2];
    for (int r = 0; r < 2; ++r)
        readers[r] = std::thread(readWhileIngesting, std::ref(queues[r]), board, vertices, std::ref(seen[r]));

    // The worker: owns the Session from here on.
    std::string workerError;
    std::thread worker([&, session = std::move(*created)]() mutable {
        const pipeline::LightSource lp{std::nullopt, files.lights};
        for (int k = 0; k < kPhotos && workerError.empty(); ++k) {
            auto added = session.addPhotos(0, {files.fitPhotos[k]}, lp, model::PhotoRole::Fit);
            if (!added) workerError = added.error().message;
            else if (auto fit = session.ingest(added->ids.front()); !fit) workerError = fit.error().message;
        }
        for (auto& q : queues) q.close();
    });
    worker.join();
    for (auto& r : readers) r.join();
    ASSERT_TRUE(workerError.empty()) << workerError;

    for (int r = 0; r < 2; ++r) {
        SCOPED_TRACE("reader " + std::to_string(r));
        EXPECT_TRUE(seen[r].problem.empty()) << seen[r].problem;
        // Every commit (one per photo added) and every refit, in order, none missing.
        ASSERT_EQ(seen[r].projectVersions.size(), static_cast<std::size_t>(kPhotos));
        for (int k = 1; k < kPhotos; ++k) EXPECT_EQ(seen[r].projectVersions[k], seen[r].projectVersions[k - 1] + 1);
        ASSERT_EQ(seen[r].modelVersions.size(), static_cast<std::size_t>(kPhotos));
        EXPECT_EQ(seen[r].modelVersions.back(), static_cast<std::uint64_t>(kPhotos));
        ASSERT_EQ(seen[r].photoCounts.size(), static_cast<std::size_t>(kPhotos));
        EXPECT_EQ(seen[r].photoCounts.back(), static_cast<std::size_t>(kPhotos));
        EXPECT_GT(seen[r].snapshotReads, static_cast<std::size_t>(kPhotos));
    }
    // The last snapshots: every photo, the model of the last ingest.
    EXPECT_EQ(board->project()->project.photos.size(), static_cast<std::size_t>(kPhotos));
    EXPECT_EQ(board->model()->version, static_cast<std::uint64_t>(kPhotos));
    EXPECT_GT(board->model()->fit.count(fit::VertexState::Fitted), 100u);
}
