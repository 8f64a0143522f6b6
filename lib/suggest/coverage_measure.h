#pragma once
// The coverage measure of the next light (SuggestMeasure::Coverage, suggest/next_light.h): how much
// a light brings each vertex closer to having been lit from everywhere a lamp can be. Per scored
// vertex and probe direction c (spread evenly over the lamp's reach, among those that light the
// vertex, N·c above the projection's threshold), d(c) is the angle from c to the nearest light that
// covers the vertex (at most π/2): a light that gave it a kept sample, or a light of this view's
// photos above its horizon whose sample was lost (cast shadow, clipping; light from there would
// be lost again). A light L that reaches the vertex (N·L, its shadow map) brings
// Σ_c max(0, d(c) − ∠(c, L)) / probes: the mean reduction of that distance over the probes, what a
// relit view between the lights taken needs (the control photos' error grows with it). Greedy
// choice of this facility-location objective spreads the lights as a farthest-point order does,
// and knows what each vertex faces and which lights it has from other views. Vertices weigh by
// their footprint in the view's image (area · N·E / distance²), as the pixels of a relit view do.
// Directions are world-frame unit vectors. CPU only; scored on a subset of at most maxVertices of
// the view's visible vertices (every s-th), which keeps the table small on dense meshes.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "model/mesh.h"
#include "samples/sample_store.h"
#include "suggest/view_samples.h"

namespace relume::suggest {

struct CoverageTable {
    std::vector<Eigen::Vector3f> probes;  // world
    std::vector<std::uint32_t> scored;    // indices into ViewSamples::vertices
    std::vector<float> distance;          // scored.size() × probes.size(): d(c), 0 where c cannot light the vertex
    std::vector<float> weight;            // per scored vertex: its footprint in the view's image (sums to 1)
};

// s needs the per-vertex photo bits (ViewSamples::photoBits).
// cameraCenter: the view's (the vertices weigh by their footprint in its image, as pixels do).
CoverageTable coverageTable(const model::Mesh& mesh, const samples::SampleStore& store, const ViewSamples& s,
                            const Eigen::Vector3f& cameraCenter, std::vector<Eigen::Vector3f> probes, float minCosLight,
                            std::size_t maxVertices, int threads);

// ∠(c, l) for every probe of the table.
std::vector<float> probeAngles(const CoverageTable& t, const Eigen::Vector3f& l);

// The footprint-weighted mean gain of light l without its cast shadows (only N·l > minCosLight):
// a quick first ranking of many candidates, before the best are simulated with their shadow map.
double coverageScoreWithoutShadows(const model::Mesh& mesh, const ViewSamples& s, const CoverageTable& t,
                                   const Eigen::Vector3f& l, float minCosLight);

// The gain of light l for scored vertex j (radians, mean over the probes); angles: probeAngles.
inline float coverageGain(const CoverageTable& t, std::size_t j, const std::vector<float>& angles) {
    const float* d = t.distance.data() + j * t.probes.size();
    float sum = 0;
    for (std::size_t c = 0; c < angles.size(); ++c) sum += d[c] > angles[c] ? d[c] - angles[c] : 0.0f;
    return sum / static_cast<float>(angles.size());
}

}  // namespace relume::suggest
