#pragma once
// Sample propagation to neighbours (METHOD.md "Propagation to neighbours", paper 4.3). Vertices
// that few photos reach (inside folds, under overhangs) borrow the samples of similar 1-ring
// neighbours, on the paper's assumption that the material is locally coherent.
//
// The coverage ratio of a vertex is its samples (measured and borrowed) over the photos of its
// view set: photos whose view's camera it faces and is not hidden from, and whose light lies in
// front of its surface (N·L above the projection's minCosLight; every light when the model keeps
// shadowed samples). A vertex below `minCoverage` receives, for every photo of its view set that
// has no sample for it, the sample of
// one 1-ring neighbour with a normal within `maxNormalAngleDeg` that has a sample from the photo:
// the one whose sample angle θ = acos(R·E) lies farthest from the mean of the vertex's sample
// angles (adding one value raises the standard deviation by more the farther it lies from the
// mean, so this is METHOD.md's "increases the standard deviation the most"); with no sample yet,
// the neighbour with the closest normal. Passes repeat, each reading the state the previous one
// left, until no vertex changes or `maxIterations` passes ran: borrowed samples travel further.
//
// Choices METHOD.md leaves open, made here:
// - Lights behind a vertex's surface are not in its view set: they can never give it a sample
//   (attached shadow), and counting them would make every vertex that faces away from half the
//   lights a receiver, borrowing its neighbours' lit samples for lights it never sees; what is
//   left are the photos lost to cast shadows, occlusion and clipping, the folds the paper means.
// - A borrowed sample is the origin's measurement as it was taken: the origin vertex's basis input
//   (its x = R·E, its light in its frame) and its colour; it never changes the sample store.
// - Over several passes a sample keeps its origin, and a vertex accepts it only when the origin's
//   normal is also within maxNormalAngleDeg of its own, so that chains cannot carry a sample
//   around a curved surface to vertices it does not describe.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "base/job.h"
#include "model/mesh.h"
#include "model/project.h"
#include "samples/sample_store.h"

namespace relume::samples {

// The project's settings are the options: enabled, minCoverage, maxNormalAngleDeg, maxIterations.
using PropagationOptions = model::PropagationSettings;

// `vertex` takes the sample that `origin` measured in the photo.
struct BorrowedSample {
    std::uint32_t vertex, origin;
};

struct Propagation {
    // Per photo of the store (in store order), the samples it lends, sorted by vertex.
    std::vector<std::vector<BorrowedSample>> borrowed;
    std::size_t receivers = 0;  // vertices given at least one sample
    std::size_t samples = 0;
    int iterations = 0;         // passes that changed something
    bool converged = true;      // false: stopped at maxIterations with vertices still changing
};

// Calls fn(photoIndex, sample) for the borrowed samples of the vertices in [begin, end), photo by
// photo: parallel loops over disjoint vertex ranges then write disjoint accumulators.
template <class Fn>
void forEachBorrowed(const Propagation& propagation, std::size_t begin, std::size_t end, Fn&& fn) {
    for (std::size_t p = 0; p < propagation.borrowed.size(); ++p) {
        const auto& list = propagation.borrowed[p];
        auto it = std::lower_bound(list.begin(), list.end(), begin,
                                   [](const BorrowedSample& b, std::size_t v) { return b.vertex < v; });
        for (; it != list.end() && it->vertex < end; ++it) fn(p, *it);
    }
}

// sees[p], one per photo of the store: which vertices the photo's view sees (photos of one view
// share the vector); minCosLight: the projection's (samples/projection.h), or −2 when the model
// keeps shadowed samples. Cancellable between passes.
Propagation propagateSamples(const model::Mesh& mesh, const model::VertexRings& rings,
                             const SampleStore& store, const std::vector<const std::vector<bool>*>& sees,
                             const PropagationOptions& options, float minCosLight, const Job& job = Job::quiet());

}  // namespace relume::samples
