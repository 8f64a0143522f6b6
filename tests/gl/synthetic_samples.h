#pragma once
// Synthetic samples for the GPU twins' tests: photos of an icosphere from cameras and lights
// around it, whose sample counts per vertex range from none to every photo.
#include <cstddef>
#include <utility>

#include "fit/fitter.h"
#include "model/mesh.h"
#include "samples/moments.h"
#include "samples/sample_store.h"

namespace relume::test {

struct SampleScene {
    model::Mesh mesh;
    samples::SampleStore store;
};

// `centres` distinct camera centres, cycled over the photos (a view each).
SampleScene makeSampleScene(int photos, unsigned seed, int centres = 1);

// The same samples read with range exponents 0, 1, 2, … kMaxRangeExponent in turn, photo by photo
// (a colour correction's headroom, samples::PhotoSamples::rangeExponent).
samples::SampleStore withRangeExponents(const samples::SampleStore& store);

// The largest difference of any moment relative to the vertex's Σ w² (first), and the vertices
// whose sample counts differ (second).
std::pair<double, std::size_t> momentDifference(const samples::Moments& a, const samples::Moments& b);

// Same degree and state for every vertex, coefficients within 1e-4 relative (the GPU engine's rule).
void expectSameFit(const fit::FitResult& cpu, const fit::FitResult& gpu);

}  // namespace relume::test
