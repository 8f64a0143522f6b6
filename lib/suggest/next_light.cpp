#include "suggest/next_light.h"

#include "suggest/coverage_measure.h"
#include "suggest/view_samples.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "base/parallel.h"
#include "model/light.h"
#include "raster/views.h"
#include "samples/moments.h"

namespace relume::suggest {
namespace {

constexpr double kPi = std::numbers::pi;



// The store's photos grouped by camera centre (samples::cameraCenterGroups): a vertex's reflected
// eye vector V = 2 (N·E) N − E is computed once per centre, and each sample's x = R·E = L·V costs
// one dot product (the same identity the moments use).
struct CentreGroups {
    std::vector<Eigen::Vector3f> centres;
    std::vector<std::uint32_t> groupOf;  // per photo of the store
};

// `order` sorted by descending x: insertion sort from the previous order (linear when little
// changed), a full sort when it moves too much.
void sortByDescendingX(std::vector<std::uint32_t>& order, const std::vector<float>& x) {
    std::size_t moves = 0;
    const std::size_t budget = 8 * order.size();
    for (std::size_t i = 1; i < order.size(); ++i) {
        const std::uint32_t item = order[i];
        std::size_t j = i;
        while (j > 0 && x[order[j - 1]] < x[item]) {
            order[j] = order[j - 1];
            --j;
            if (++moves > budget) {
                order[j] = item;
                std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return x[a] > x[b]; });
                return;
            }
        }
        order[j] = item;
    }
}

// One range of vertices' part of ViewSamples (offsets relative to its own angles).
void gatherRange(const model::Mesh& mesh, const samples::SampleStore& store, const CentreGroups& groups,
                 const model::Camera& view, const raster::CameraDepthMap& depth, const SuggestOptions& o,
                 std::size_t begin, std::size_t end, ViewSamples& s) {
    const Eigen::Vector3f center = view.center().cast<float>();
    std::vector<float> angles;
    std::vector<Eigen::Vector3f> reflectedEyes(groups.centres.size());
    // The photos in the order of the previous vertex's x: neighbouring vertices (consecutive in
    // most meshes) see the lights in nearly the same order, so re-sorting costs little.
    std::vector<float> x(store.photos().size());
    std::vector<std::uint32_t> order(store.photos().size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    for (std::size_t vi = begin; vi < end; ++vi) {
        const auto v = static_cast<std::uint32_t>(vi);
        const Eigen::Vector3f& p = mesh.positions[v];
        const Eigen::Vector3f& n = mesh.normals[v];
        const Eigen::Vector3f e = (center - p).normalized();
        const float ne = n.dot(e);
        if (!(ne > o.minCosView)) continue;
        const auto pix = view.project(p.cast<double>());
        if (!pix || pix->x() < 0 || pix->y() < 0 || pix->x() >= view.width || pix->y() >= view.height) continue;
        if (!depth.visible(p, n)) continue;
        const float thetaMax = std::acos(std::min(ne, 1.0f)) + static_cast<float>(o.margin);
        for (std::size_t g = 0; g < groups.centres.size(); ++g) {
            const Eigen::Vector3f ep = (groups.centres[g] - p).normalized();
            reflectedEyes[g] = 2.0f * n.dot(ep) * n - ep;
        }
        const auto& photos = store.photos();
        for (std::size_t i = 0; i < photos.size(); ++i) x[i] = photos[i].light().dot(reflectedEyes[groups.groupOf[i]]);
        sortByDescendingX(order, x);
        // θ = acos(x) falls as x rises, and the clamps keep the order: the angles come out sorted.
        angles.clear();
        std::uint32_t* bits = nullptr;  // the light measure's bits of this vertex
        if (s.photoWords) {
            s.photoBits.resize(s.photoBits.size() + s.photoWords, 0u);
            bits = s.photoBits.data() + s.photoBits.size() - s.photoWords;
        }
        for (const std::uint32_t i : order) {
            if (!photos[i].has(v)) continue;
            angles.push_back(std::min(acosFast(std::clamp(x[i], -1.0f, 1.0f)), thetaMax));
            if (bits) bits[i / 32] |= 1u << (i % 32);
        }
        s.vertices.push_back(v);
        s.eyes.push_back(e);
        s.thetaMax.push_back(thetaMax);
        s.angles.insert(s.angles.end(), angles.begin(), angles.end());
        s.offsets.push_back(static_cast<std::uint32_t>(s.angles.size()));
    }
}

// In parallel blocks, joined in vertex order.
ViewSamples gatherSamples(const model::Mesh& mesh, const samples::SampleStore& store, const model::Camera& view,
                          const SuggestOptions& o, const Job& job) {
    const raster::CameraDepthMap depth(mesh, view, o.depthMapSize, job.threads());
    CentreGroups groups;
    groups.centres = samples::cameraCenterGroups(store, groups.groupOf);
    constexpr std::size_t kBlock = 16384;
    const std::size_t n = mesh.vertexCount();
    std::vector<ViewSamples> parts((n + kBlock - 1) / kBlock);
    const bool bits = o.measure == SuggestMeasure::LightAngle || o.measure == SuggestMeasure::Coverage;
    const auto photoWords = bits ? static_cast<std::uint32_t>((store.photos().size() + 31) / 32) : 0u;
    for (auto& part : parts) part.photoWords = photoWords;
    parallelTasks(static_cast<int>(parts.size()), job.threads(), [&](int b) {
        const auto begin = static_cast<std::size_t>(b) * kBlock;
        gatherRange(mesh, store, groups, view, depth, o, begin, std::min(n, begin + kBlock),
                    parts[static_cast<std::size_t>(b)]);
    });
    ViewSamples s;
    s.photoWords = photoWords;
    std::size_t vertices = 0, angles = 0;
    for (const auto& part : parts) vertices += part.vertices.size(), angles += part.angles.size();
    s.vertices.reserve(vertices);
    s.eyes.reserve(vertices);
    s.thetaMax.reserve(vertices);
    s.offsets.reserve(vertices + 1);
    s.angles.reserve(angles);
    s.photoBits.reserve(vertices * photoWords);
    s.offsets.push_back(0);
    for (const auto& part : parts) {
        const auto base = static_cast<std::uint32_t>(s.angles.size());
        s.vertices.insert(s.vertices.end(), part.vertices.begin(), part.vertices.end());
        s.eyes.insert(s.eyes.end(), part.eyes.begin(), part.eyes.end());
        s.thetaMax.insert(s.thetaMax.end(), part.thetaMax.begin(), part.thetaMax.end());
        s.angles.insert(s.angles.end(), part.angles.begin(), part.angles.end());
        s.photoBits.insert(s.photoBits.end(), part.photoBits.begin(), part.photoBits.end());
        for (std::uint32_t offset : part.offsets) s.offsets.push_back(base + offset);
    }
    return s;
}

// The light that would fill the middle α of the gap: E rotated by α towards N is R*, reflected
// about N it is L*. When E ∥ N any axis perpendicular to N serves: the one from N × x (or N × y).
Eigen::Vector3f wantedLight(const Eigen::Vector3f& e, const Eigen::Vector3f& n, float alpha) {
    Eigen::Vector3f axis = e.cross(n);
    if (axis.norm() < 1e-6f) {
        axis = n.cross(Eigen::Vector3f::UnitX());
        if (axis.norm() < 1e-3f) axis = n.cross(Eigen::Vector3f::UnitY());
    }
    const Eigen::Vector3f r = Eigen::AngleAxisf(alpha, axis.normalized()) * e;
    return (2.0f * n.dot(r) * n - r).normalized();
}

// The largest gap of vertex k (anchors 0 and θ_max) and its middle.
std::pair<float, float> largestGap(const ViewSamples& s, std::size_t k) {
    float previous = 0, gap = 0, middle = 0;
    auto consider = [&](float a) {
        if (a - previous > gap) {
            gap = a - previous;
            middle = 0.5f * (a + previous);
        }
        previous = a;
    };
    for (std::uint32_t i = s.offsets[k]; i < s.offsets[k + 1]; ++i) consider(s.angles[i]);
    consider(s.thetaMax[k]);
    return {gap, middle};
}

// The light measure's photos for a candidate l: within π/2 of it, nearest first (ties in the
// store's order), and every photo's cosine with it.
LightOrder nearerLights(const samples::SampleStore& store, const Eigen::Vector3f& l) {
    LightOrder order;
    for (std::uint32_t i = 0; i < store.photos().size(); ++i) {
        order.cosines.push_back(l.dot(store.photos()[i].light()));
        if (order.cosines.back() > 0) order.photos.push_back(i);
    }
    std::stable_sort(order.photos.begin(), order.photos.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return order.cosines[a] > order.cosines[b]; });
    return order;
}

// METHOD's gain: the θ distance from the sample the light would give to the vertex's closest
// existing sample angle; a vertex without one gains its whole range θ_max.
float reflectionGain(const ViewSamples& s, std::size_t k, const Eigen::Vector3f& n, const Eigen::Vector3f& l) {
    const float x = samples::reflectedDotEye(n, l, s.eyes[k]);
    const float theta = std::min(acosFast(std::clamp(x, -1.0f, 1.0f)), s.thetaMax[k]);
    float closest = s.thetaMax[k];
    const float* first = s.angles.data() + s.offsets[k];
    const float* last = s.angles.data() + s.offsets[k + 1];
    const float* above = std::lower_bound(first, last, theta);  // angles are sorted
    if (above != last) closest = std::min(closest, *above - theta);
    if (above != first) closest = std::min(closest, theta - *(above - 1));
    return closest;
}

// The light measure's gain: the angle to the nearest light that gave the vertex a sample, at most
// the hemisphere's radius π/2 (also the gain of a vertex without a sample). `nearer` holds the
// photos whose light is within π/2 of the candidate, nearest first: most vertices stop at the first.
float lightAngleGain(const ViewSamples& s, std::size_t k, const LightOrder& nearer) {
    for (const std::uint32_t i : nearer.photos)
        if (s.kept(k, i)) return acosFast(std::min(nearer.cosines[i], 1.0f));
    return acosFast(0.0f);
}

void scoreOnCpu(const model::Mesh& mesh, const ViewSamples& s, const Eigen::Vector3f& l, const LightOrder& nearer,
                const SuggestOptions& o, int threads, std::vector<float>& partial, std::vector<std::uint8_t>& lit) {
    const raster::ShadowMap shadow(mesh, l, o.shadowMapSize, threads);
    const bool lightAngle = o.measure == SuggestMeasure::LightAngle;
    parallelRanges(s.vertices.size(), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t k = begin; k < end; ++k) {
            const std::uint32_t v = s.vertices[k];
            const Eigen::Vector3f& n = mesh.normals[v];
            if (!(n.dot(l) > o.minCosLight) || !shadow.unoccluded(mesh.positions[v], n)) continue;
            partial[k] = lightAngle ? lightAngleGain(s, k, nearer) : reflectionGain(s, k, n, l);
            lit[k] = 1;
        }
    });
}

// The coverage measure's gains of light l (suggest/coverage_measure.h), per vertex of the table.
void scoreCoverage(const model::Mesh& mesh, const ViewSamples& s, const CoverageTable& table, const Eigen::Vector3f& l,
                   const SuggestOptions& o, int threads, std::vector<float>& partial, std::vector<std::uint8_t>& lit) {
    const raster::ShadowMap shadow(mesh, l, o.shadowMapSize, threads);
    const std::vector<float> angles = probeAngles(table, l);
    parallelRanges(table.scored.size(), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t j = begin; j < end; ++j) {
            const std::size_t k = table.scored[j];
            const std::uint32_t v = s.vertices[k];
            const Eigen::Vector3f& n = mesh.normals[v];
            if (!(n.dot(l) > o.minCosLight) || !shadow.unoccluded(mesh.positions[v], n)) continue;
            partial[k] = table.weight[j] * coverageGain(table, j, angles);
            lit[k] = 1;
        }
    });
}

Expected<ScoredLight> score(const model::Mesh& mesh, const samples::SampleStore& store, const ViewSamples& s,
                            const Candidate& c, const SuggestOptions& o, int threads, GpuScorer* gpu,
                            const CoverageTable* coverage) {
    ScoredLight out;
    out.light = c;
    const Eigen::Vector3f l = c.world.cast<float>();
    if (coverage) {  // the mean gain over the scored vertices
        std::vector<float> partial(s.vertices.size(), 0.0f);
        std::vector<std::uint8_t> lit(s.vertices.size(), 0);
        scoreCoverage(mesh, s, *coverage, l, o, threads, partial, lit);
        for (std::size_t k = 0; k < partial.size(); ++k) out.score += partial[k];
        for (std::size_t k = 0; k < lit.size(); ++k) out.lit += lit[k];
        // The weights sum to 1: the score is the footprint-weighted mean gain.
        const double scored = static_cast<double>(std::max<std::size_t>(1, coverage->scored.size()));
        out.lit = static_cast<std::size_t>(std::lround(out.lit * static_cast<double>(s.vertices.size()) / scored));
        out.meanGainDeg = out.score * 180.0 / kPi;
        return out;
    }
    const LightOrder nearer = o.measure == SuggestMeasure::LightAngle ? nearerLights(store, l) : LightOrder{};
    std::vector<float> partial(s.vertices.size(), 0.0f);
    std::vector<std::uint8_t> lit(s.vertices.size(), 0);
    if (gpu) {
        if (auto st = gpu->score(mesh, l, o, nearer, partial, lit); !st) return std::unexpected(st.error());
    } else {
        scoreOnCpu(mesh, s, l, nearer, o, threads, partial, lit);
    }
    for (std::size_t k = 0; k < partial.size(); ++k) {
        out.score += partial[k];
        out.lit += lit[k];
    }
    out.meanGainDeg = s.vertices.empty() ? 0.0 : out.score / static_cast<double>(s.vertices.size()) * 180.0 / kPi;
    // The light measure ranks by the mean gain of the vertices the light reaches: a sum favours
    // the high lights that reach the most vertices, and leaves the low ones, which the control
    // photos (and the object's relighting) need as much, to the end. A light counts as reaching
    // at least kMinLitShare of the visible vertices, so that a few unsampled vertices at the
    // horizon cannot outrank the lights the whole view needs.
    if (o.measure == SuggestMeasure::LightAngle) {
        constexpr double kMinLitShare = 0.05;
        const double reach = std::max(static_cast<double>(out.lit), kMinLitShare * static_cast<double>(s.vertices.size()));
        out.score = reach > 0 ? out.score / reach : 0.0;
    }
    return out;
}

// `count` directions spread evenly over the zone of the lp hemisphere with z ≥ zMin (a golden
// spiral, uniform in z: uniform on the sphere).
std::vector<Eigen::Vector3d> spreadDirections(int count, double zMin) {
    std::vector<Eigen::Vector3d> out;
    const double golden = kPi * (3.0 - std::sqrt(5.0));
    for (int i = 0; i < count; ++i) {
        const double z = zMin + (1.0 - zMin) * (i + 0.5) / count;
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        out.emplace_back(r * std::cos(golden * i), r * std::sin(golden * i), z);
    }
    return out;
}

// Adds `world` to the candidates unless one lies within 2° of it; whether it was added.
bool addDistinct(std::vector<Candidate>& candidates, const Eigen::Vector3d& world) {
    const bool repeats = std::any_of(candidates.begin(), candidates.end(), [&](const Candidate& c) {
        return c.world.dot(world) > std::cos(2.0 * kPi / 180.0);
    });
    if (!repeats) candidates.push_back({world, "", -1});
    return !repeats;
}

// An lp direction below z = minZ moved up to it at the same azimuth: the nearest one a lamp reaches.
Eigen::Vector3d withinReach(const Eigen::Vector3d& lp, double minZ) {
    if (lp.z() >= minZ) return lp;
    const Eigen::Vector2d across(lp.x(), lp.y());
    const Eigen::Vector2d dir = across.norm() > 1e-12 ? Eigen::Vector2d(across.normalized()) : Eigen::Vector2d(1, 0);
    const double horizontal = std::sqrt(std::max(0.0, 1.0 - minZ * minZ));
    return {horizontal * dir.x(), horizontal * dir.y(), minZ};
}

// The coverage measure's first ranking: the `keep` candidates that score best without their cast
// shadows (votes follow their bins).
void keepBestWithoutShadows(const model::Mesh& mesh, const ViewSamples& s, const CoverageTable& table,
                            const SuggestOptions& o, std::size_t keep, int threads, std::vector<Candidate>& toScore,
                            std::vector<double>& binVotes) {
    std::vector<double> quick(toScore.size());
    parallelRanges(toScore.size(), threads, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i)
            quick[i] = coverageScoreWithoutShadows(mesh, s, table, toScore[i].world.cast<float>(),
                                                   static_cast<float>(o.minCosLight));
    });
    std::vector<std::size_t> order(toScore.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return quick[a] > quick[b]; });
    order.resize(std::min(keep, order.size()));
    std::vector<Candidate> best;
    std::vector<double> bestVotes;
    for (std::size_t i : order) {
        best.push_back(toScore[i]);
        bestVotes.push_back(i < binVotes.size() ? binVotes[i] : 0.0);
    }
    toScore = std::move(best);
    binVotes = std::move(bestVotes);
}

}  // namespace

Expected<SuggestResult> suggestLights(const model::Mesh& mesh, const samples::SampleStore& store,
                                      const model::Camera& view, const SuggestOptions& o,
                                      const std::optional<std::vector<Candidate>>& candidates, const Job& job,
                                      GpuScorer* gpu) {
    job.report(0.0, "gathering the view's samples");
    const ViewSamples s = gatherSamples(mesh, store, view, o, job);
    if (s.vertices.empty())
        return fail("no vertex of the mesh is visible from the view (check its camera: `relume align`)");
    SuggestResult result;
    result.visible = s.vertices.size();
    if (o.measure == SuggestMeasure::Coverage) gpu = nullptr;  // a CPU measure (suggest/coverage_measure.h)
    if (gpu)
        if (auto st = gpu->prepare(mesh, s); !st) return std::unexpected(st.error());

    std::vector<Candidate> toScore;
    std::vector<double> binVotes;
    const bool limited = !std::isnan(o.minElevationDeg);
    const double minZ = limited ? std::sin(o.minElevationDeg * kPi / 180.0) : -2.0;  // lp z of the limit
    if (candidates) {
        if (candidates->empty()) return fail("no candidate direction to rank");
        for (const auto& c : *candidates) {
            if (model::worldToLp(c.world, view).z() < minZ - 1e-9) ++result.leftOut;
            else toScore.push_back(c);
        }
        if (toScore.empty())
            return fail("every candidate direction lies below " + std::to_string(static_cast<int>(o.minElevationDeg)) +
                        "° elevation, out of the lamp's reach");
        double gapSum = 0;
        for (std::size_t k = 0; k < s.vertices.size(); ++k) gapSum += largestGap(s, k).first;
        result.meanGapDeg = gapSum / static_cast<double>(s.vertices.size()) * 180.0 / kPi;
    } else {
        // Votes, binned over azimuth and polar angle in the view's lp frame.
        const int bins = o.azimuthBins * o.polarBins;
        std::vector<double> weight(bins, 0.0);
        std::vector<Eigen::Vector3d> sum(bins, Eigen::Vector3d::Zero());
        // Each vertex's vote in parallel, then summed in vertex order (the same sums whatever the
        // thread count).
        struct Vote {
            float gap = 0;
            int bin = -1;
            Eigen::Vector3f light = Eigen::Vector3f::Zero();
        };
        std::vector<Vote> votes(s.vertices.size());
        parallelRanges(s.vertices.size(), job.threads(), [&](std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k < end; ++k) {
                const auto [gap, alpha] = largestGap(s, k);
                votes[k].gap = gap;
                if (!(gap > 0)) continue;
                const Eigen::Vector3f lw = wantedLight(s.eyes[k], mesh.normals[s.vertices[k]], alpha);
                const Eigen::Vector3d lp = model::worldToLp(lw.cast<double>(), view);
                double azimuth = std::atan2(lp.y(), lp.x());
                if (azimuth < 0) azimuth += 2 * kPi;
                const double polar = std::acos(std::clamp(lp.z(), -1.0, 1.0));
                const int a = std::min(o.azimuthBins - 1, static_cast<int>(azimuth / (2 * kPi) * o.azimuthBins));
                const int p = std::min(o.polarBins - 1, static_cast<int>(polar / kPi * o.polarBins));
                votes[k].bin = p * o.azimuthBins + a;
                votes[k].light = lw;
            }
        });
        double gapSum = 0;
        for (const Vote& vote : votes) {
            gapSum += vote.gap;
            if (vote.bin < 0) continue;
            const double w = 0.5 * vote.gap;
            weight[vote.bin] += w;
            sum[vote.bin] += w * vote.light.cast<double>();
        }
        result.meanGapDeg = gapSum / static_cast<double>(s.vertices.size()) * 180.0 / kPi;
        std::vector<int> order(bins);
        for (int i = 0; i < bins; ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](int x, int y) { return weight[x] > weight[y]; });
        // The heaviest bins' mean directions, each moved up to the lamp's reach if below it; a
        // moved one that lands on an earlier representative (within 2°) gives way to the next bin.
        for (int i = 0; i < bins && static_cast<int>(toScore.size()) < o.representatives; ++i) {
            const int b = order[i];
            if (!(weight[b] > 0) || sum[b].norm() < 1e-12) break;
            const Eigen::Vector3d lp = model::worldToLp(sum[b].normalized(), view);
            if (!addDistinct(toScore, model::lpToWorld(withinReach(lp, minZ), view))) continue;
            result.movedUp += lp.z() < minZ;
            binVotes.push_back(weight[b]);
        }
        if (toScore.empty()) return fail("no vertex of the view has an angular gap left to fill");
        if (o.measure != SuggestMeasure::Reflection)
            for (const Eigen::Vector3d& lp : spreadDirections(o.spreadCandidates, std::max(0.0, minZ)))
                addDistinct(toScore, model::lpToWorld(lp, view));
    }
    std::optional<CoverageTable> coverage;
    if (o.measure == SuggestMeasure::Coverage) {
        std::vector<Eigen::Vector3f> probes;
        for (const Eigen::Vector3d& lp : spreadDirections(o.coverageProbes, std::max(0.0, minZ)))
            probes.push_back(model::lpToWorld(lp, view).cast<float>());
        coverage = coverageTable(mesh, store, s, view.center().cast<float>(), std::move(probes),
                                 static_cast<float>(o.minCosLight), o.coverageVertices, job.threads());
        // The voted bins and the spread directions: ranked first without their cast shadows, and
        // only the best `representatives` simulated with a shadow map, as the bins alone were.
        // Candidates the user gives are all simulated (each is an answer the user wants ranked).
        if (!candidates)
            keepBestWithoutShadows(mesh, s, *coverage, o, static_cast<std::size_t>(std::max(1, o.representatives)),
                                   job.threads(), toScore, binVotes);
    }
    for (std::size_t i = 0; i < toScore.size(); ++i) {
        job.checkCancelled();
        job.report(0.1 + 0.9 * static_cast<double>(i) / toScore.size(), "simulating candidate lights");
        auto sl = score(mesh, store, s, toScore[i], o, job.threads(), gpu, coverage ? &*coverage : nullptr);
        if (!sl) return std::unexpected(sl.error());
        if (i < binVotes.size()) sl->votes = binVotes[i];
        result.ranked.push_back(std::move(*sl));
    }
    // Equal scores (every vertex without a sample gains the same with the light measure): the
    // light that reaches more vertices first.
    std::stable_sort(result.ranked.begin(), result.ranked.end(), [](const ScoredLight& a, const ScoredLight& b) {
        return a.score > b.score || (a.score == b.score && a.lit > b.lit);
    });
    job.report(1.0, "simulating candidate lights");
    return result;
}

}  // namespace relume::suggest
