#include "suggest/coverage_measure.h"

#include <algorithm>

#include "base/parallel.h"

namespace relume::suggest {

namespace {

// A third of the area of every triangle around each vertex.
std::vector<float> vertexAreas(const model::Mesh& mesh) {
    std::vector<float> area(mesh.vertexCount(), 0.0f);
    for (const auto& t : mesh.triangles) {
        const float a = 0.5f * (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]).norm();
        for (int i = 0; i < 3; ++i) area[t[i]] += a / 3.0f;
    }
    return area;
}

}  // namespace

CoverageTable coverageTable(const model::Mesh& mesh, const samples::SampleStore& store, const ViewSamples& s,
                            const Eigen::Vector3f& cameraCenter, std::vector<Eigen::Vector3f> probes, float minCosLight,
                            std::size_t maxVertices, int threads) {
    CoverageTable t;
    t.probes = std::move(probes);
    const std::size_t stride = std::max<std::size_t>(1, (s.vertices.size() + maxVertices - 1) / std::max<std::size_t>(1, maxVertices));
    for (std::size_t k = 0; k < s.vertices.size(); k += stride) t.scored.push_back(static_cast<std::uint32_t>(k));
    // Each scored vertex weighs what it covers of the image: area · cos(view angle) / distance².
    const std::vector<float> area = vertexAreas(mesh);
    double total = 0;
    for (const std::uint32_t k : t.scored) {
        const std::uint32_t v = s.vertices[k];
        const float distance2 = (cameraCenter - mesh.positions[v]).squaredNorm();
        t.weight.push_back(area[v] * std::max(0.0f, mesh.normals[v].dot(s.eyes[k])) / std::max(distance2, 1e-30f));
        total += t.weight.back();
    }
    for (float& w : t.weight) w = total > 0 ? static_cast<float>(w / total) : 1.0f / static_cast<float>(t.weight.size());
    const std::size_t probeCount = t.probes.size(), photos = store.photos().size();
    // A light of this view's photos that was above a vertex's horizon covers it, kept or lost (to a
    // cast shadow, to clipping): light from there would be lost again. Other views' photos cover
    // the vertices they kept (the others they may not have seen).
    std::vector<bool> thisView(photos);
    for (std::size_t i = 0; i < photos; ++i) thisView[i] = store.photos()[i].cameraCenter() == cameraCenter;
    // Cosines between every probe and every photo's light, once.
    std::vector<float> cosine(probeCount * photos);
    for (std::size_t c = 0; c < probeCount; ++c)
        for (std::size_t i = 0; i < photos; ++i) cosine[c * photos + i] = t.probes[c].dot(store.photos()[i].light());
    t.distance.assign(t.scored.size() * probeCount, 0.0f);
    parallelRanges(t.scored.size(), threads, [&](std::size_t begin, std::size_t end) {
        std::vector<std::uint32_t> kept;
        for (std::size_t j = begin; j < end; ++j) {
            const std::size_t k = t.scored[j];
            const Eigen::Vector3f& n = mesh.normals[s.vertices[k]];
            kept.clear();
            for (std::uint32_t i = 0; i < photos; ++i)
                if (s.kept(k, i) || (thisView[i] && n.dot(store.photos()[i].light()) > minCosLight)) kept.push_back(i);
            float* d = t.distance.data() + j * probeCount;
            for (std::size_t c = 0; c < probeCount; ++c) {
                if (!(n.dot(t.probes[c]) > minCosLight)) continue;  // no lamp there lights the vertex
                float nearest = 0.0f;  // cos of the nearest light that gave a sample; π/2 at most
                for (const std::uint32_t i : kept) nearest = std::max(nearest, cosine[c * photos + i]);
                d[c] = acosFast(std::min(nearest, 1.0f));
            }
        }
    });
    return t;
}

std::vector<float> probeAngles(const CoverageTable& t, const Eigen::Vector3f& l) {
    std::vector<float> angles(t.probes.size());
    for (std::size_t c = 0; c < angles.size(); ++c) angles[c] = acosFast(std::clamp(t.probes[c].dot(l), -1.0f, 1.0f));
    return angles;
}

double coverageScoreWithoutShadows(const model::Mesh& mesh, const ViewSamples& s, const CoverageTable& t,
                                   const Eigen::Vector3f& l, float minCosLight) {
    const std::vector<float> angles = probeAngles(t, l);
    double score = 0;
    for (std::size_t j = 0; j < t.scored.size(); ++j)
        if (mesh.normals[s.vertices[t.scored[j]]].dot(l) > minCosLight) score += t.weight[j] * coverageGain(t, j, angles);
    return score;
}

}  // namespace relume::suggest
