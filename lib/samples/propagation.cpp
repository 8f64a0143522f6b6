#include "samples/propagation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "base/parallel.h"

namespace relume::samples {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
constexpr std::size_t kBlock = 4096;  // vertices a task; loans are gathered in block order

// The loans so far: a vertex that received anything has a slot, and its slot a row with the
// origin of its loan from each photo (kNone: none). Only receivers pay for rows.
struct Loans {
    std::size_t photos = 0;
    std::vector<std::uint32_t> slot;     // per vertex
    std::vector<std::uint32_t> origins;  // slots × photos
    std::uint32_t origin(std::size_t p, std::uint32_t v) const {
        return slot[v] == kNone ? kNone : origins[slot[v] * photos + p];
    }
    void set(std::size_t p, std::uint32_t v, std::uint32_t o) {
        if (slot[v] == kNone) {
            slot[v] = static_cast<std::uint32_t>(origins.size() / photos);
            origins.resize(origins.size() + photos, kNone);
        }
        origins[slot[v] * photos + p] = o;
    }
};

class Propagator {
public:
    Propagator(const model::Mesh& mesh, const model::VertexRings& rings, const SampleStore& store,
               const std::vector<const std::vector<bool>*>& sees, const PropagationOptions& options,
               float minCosLight, int threads)
        : m_mesh(mesh), m_rings(rings), m_store(store), m_sees(sees), m_minCosLight(minCosLight),
          m_minCos(static_cast<float>(std::cos(options.maxNormalAngleDeg * 3.14159265358979323846 / 180.0))),
          m_minCoverage(options.minCoverage), m_threads(threads) {
        const std::size_t n = mesh.vertexCount();
        m_loans.photos = store.photos().size();
        m_loans.slot.assign(n, kNone);
        m_samples.assign(n, 0);
        m_viewSet.assign(n, 0);
        parallelRanges(n, threads, [&](std::size_t begin, std::size_t end) {
            for (std::size_t p = 0; p < store.photos().size(); ++p) {
                const auto& photo = store.photos()[p];
                for (std::size_t v = begin; v < end; ++v) {
                    m_viewSet[v] += reachable(p, v);
                    m_samples[v] += photo.has(static_cast<std::uint32_t>(v));
                }
            }
        }, 64);
    }

    // One pass over the vertices below the coverage threshold; returns the loans it made.
    std::size_t pass() {
        const std::size_t n = m_mesh.vertexCount();
        const int tasks = static_cast<int>((n + kBlock - 1) / kBlock);
        std::vector<std::vector<Loan>> perTask(static_cast<std::size_t>(tasks));
        parallelTasks(tasks, m_threads, [&](int t) {
            const std::size_t begin = static_cast<std::size_t>(t) * kBlock;
            lendTo(begin, std::min(n, begin + kBlock), perTask[static_cast<std::size_t>(t)]);
        });
        std::size_t made = 0;
        for (const auto& loans : perTask)
            for (const Loan& l : loans) {
                m_loans.set(l.photo, l.vertex, l.origin);
                ++m_samples[l.vertex];
                ++made;
            }
        return made;
    }

private:
    struct Loan {
        std::uint32_t photo, vertex, origin;
    };

    // The loans to the vertices in [begin, end), from the state the previous pass left.
    void lendTo(std::size_t begin, std::size_t end, std::vector<Loan>& made) const {
        for (std::size_t v = begin; v < end; ++v) {
            if (!wants(v)) continue;
            const auto vu = static_cast<std::uint32_t>(v);
            const double mean = meanAngle(vu);
            const bool anySample = m_samples[v] > 0;
            for (std::size_t p = 0; p < m_loans.photos; ++p) {
                if (!reachable(p, v) || hasSample(p, vu)) continue;
                std::uint32_t best = kNone;
                double bestScore = -std::numeric_limits<double>::infinity();
                for (const std::uint32_t* u = m_rings.begin(v); u != m_rings.end(v); ++u) {
                    if (!hasSample(p, *u)) continue;
                    const float cosNeighbour = m_mesh.normals[*u].dot(m_mesh.normals[v]);
                    if (cosNeighbour < m_minCos) continue;
                    const std::uint32_t o = originOf(p, *u);
                    if (m_mesh.normals[o].dot(m_mesh.normals[v]) < m_minCos) continue;
                    const double score = anySample ? std::abs(angle(p, o) - mean) : cosNeighbour;
                    if (score > bestScore) bestScore = score, best = o;  // rings are sorted: ties go to the lowest index
                }
                if (best != kNone) made.push_back({static_cast<std::uint32_t>(p), vu, best});
            }
        }
    }

public:
    Propagation result(int iterations, bool converged) const {
        Propagation r;
        r.iterations = iterations;
        r.converged = converged;
        r.borrowed.resize(m_loans.photos);
        for (std::uint32_t v = 0; v < m_mesh.vertexCount(); ++v) {  // in vertex order: each list sorted
            if (m_loans.slot[v] == kNone) continue;
            ++r.receivers;
            for (std::size_t p = 0; p < m_loans.photos; ++p)
                if (const std::uint32_t o = m_loans.origin(p, v); o != kNone) r.borrowed[p].push_back({v, o});
        }
        for (const auto& list : r.borrowed) r.samples += list.size();
        return r;
    }

private:
    // Photo p could give vertex v a sample: its view sees v, and its light is in front of v's
    // surface (unless shadowed samples are kept).
    bool reachable(std::size_t p, std::size_t v) const {
        return (*m_sees[p])[v] && m_mesh.normals[v].dot(m_store.photos()[p].light()) > m_minCosLight;
    }
    bool wants(std::size_t v) const {
        return m_viewSet[v] > 0 && static_cast<double>(m_samples[v]) < m_minCoverage * m_viewSet[v];
    }
    bool hasSample(std::size_t p, std::uint32_t v) const {
        return m_store.photos()[p].has(v) || m_loans.origin(p, v) != kNone;
    }
    std::uint32_t originOf(std::size_t p, std::uint32_t v) const {
        return m_store.photos()[p].has(v) ? v : m_loans.origin(p, v);
    }
    // θ = acos(R·E) of the origin's sample from photo p.
    double angle(std::size_t p, std::uint32_t origin) const {
        const auto& photo = m_store.photos()[p];
        const Eigen::Vector3f e = (photo.cameraCenter() - m_mesh.positions[origin]).normalized();
        const float x = reflectedDotEye(m_mesh.normals[origin], photo.light(), e);
        return std::acos(std::clamp(static_cast<double>(x), -1.0, 1.0));
    }
    double meanAngle(std::uint32_t v) const {
        double sum = 0;
        int count = 0;
        for (std::size_t p = 0; p < m_loans.photos; ++p)
            if (hasSample(p, v)) sum += angle(p, originOf(p, v)), ++count;
        return count ? sum / count : 0.0;
    }

    const model::Mesh& m_mesh;
    const model::VertexRings& m_rings;
    const SampleStore& m_store;
    const std::vector<const std::vector<bool>*>& m_sees;
    const float m_minCosLight;
    const float m_minCos;
    const double m_minCoverage;
    const int m_threads;
    Loans m_loans;
    std::vector<std::uint32_t> m_samples, m_viewSet;  // per vertex: measured + borrowed; photos that see it
};

}  // namespace

Propagation propagateSamples(const model::Mesh& mesh, const model::VertexRings& rings, const SampleStore& store,
                             const std::vector<const std::vector<bool>*>& sees, const PropagationOptions& options,
                             float minCosLight, const Job& job) {
    Propagator propagator(mesh, rings, store, sees, options, minCosLight, job.threads());
    int iterations = 0;
    bool converged = false;
    for (int k = 0; k < options.maxIterations; ++k) {
        job.checkCancelled();
        job.report(static_cast<double>(k) / options.maxIterations, "propagating samples");
        if (propagator.pass() == 0) {
            converged = true;
            break;
        }
        ++iterations;
    }
    return propagator.result(iterations, converged);
}

}  // namespace relume::samples
