#include "cmd_bench_scale.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "base/parallel.h"
#include "fit/fitter.h"
#include "fit/gpu_fitter.h"
#include "model/light.h"
#include "samples/gpu_moments.h"
#include "synth/acquisition.h"
#include "synth/shapes.h"

namespace relume::cli {
using nlohmann::json;

namespace {

double secondsSince(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Every vertex keeps a sample in every photo; colours from a hash (no generator state to share
// between the threads that fill the photos).
samples::SampleStore fullStore(const model::Mesh& mesh, int photos, int threads) {
    const auto lights = synth::hemisphereLights(photos, 15, 85, 0.0, 5);
    std::vector<samples::PhotoSamples> filled(static_cast<std::size_t>(photos));
    parallelTasks(photos, threads, [&](int p) {
        samples::PhotoSamples ps(p + 1, mesh.vertexCount(), {0.0f, 0.0f, 4.0f}, lights[static_cast<std::size_t>(p)].cast<float>());
        for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v) {
            const std::uint32_t h = (v * 2654435761u) ^ (static_cast<std::uint32_t>(p) * 40503u);
            ps.append(v, {static_cast<std::uint16_t>(2000 + h % 50000), static_cast<std::uint16_t>(2000 + (h >> 8) % 50000),
                          static_cast<std::uint16_t>(2000 + (h >> 16) % 50000)});
        }
        ps.finish();
        filled[static_cast<std::size_t>(p)] = std::move(ps);
    });
    samples::SampleStore store(mesh.vertexCount());
    for (auto& ps : filled) store.add(std::move(ps));
    return store;
}

}  // namespace

Expected<json> runScaleBench(const ScaleBenchArgs& a, gpu::Context& context, const Job& job) {
    const int side = a.quick ? 1000 : 3163;  // 1,000,000 or 10,004,569 vertices
    const int photos = a.quick ? 40 : 200;
    const auto model = model::ReflectanceModel::CosCubic;
    auto start = std::chrono::steady_clock::now();
    const model::Mesh mesh = synth::makeWavyGrid(side, side);
    if (!a.json)
        std::cerr << "preparing " << mesh.vertexCount() << " vertices × " << photos << " photos, every sample kept…" << std::endl;
    const samples::SampleStore store = fullStore(mesh, photos, job.threads());
    const double prepare = secondsSince(start);

    auto gpuMoments = samples::GpuMoments::create(context);
    if (!gpuMoments) return std::unexpected(gpuMoments.error());
    auto gpuFitter = fit::GpuFitter::create(context);
    if (!gpuFitter) return std::unexpected(gpuFitter.error());
    samples::GpuMomentsOptions mo;
    mo.memoryBudget = a.memoryBudget;
    fit::GpuFitOptions fo;
    fo.memoryBudget = a.memoryBudget;
    samples::Moments gpuSums;
    fit::FitResult gpuFit;
    start = std::chrono::steady_clock::now();
    if (auto st = gpuMoments->build(model, mesh, store, gpuSums, mo, job); !st) return std::unexpected(st.error());
    const double gpuMomentSeconds = secondsSince(start);
    if (auto st = gpuFitter->fit(gpuSums, {}, gpuFit, fo, job); !st) return std::unexpected(st.error());
    const double gpuSeconds = secondsSince(start);

    start = std::chrono::steady_clock::now();
    const auto cpuSums = samples::Moments::build(model, mesh, store, job.threads());
    fit::FitResult cpuFit;
    fit::fitVertices(cpuSums, {}, job, cpuFit);
    const double cpuSeconds = secondsSince(start);

    // Every 997th vertex: the GPU's coefficients against the CPU's, relative to the largest.
    double worst = 0;
    std::size_t compared = 0, stateDiffers = 0;
    for (std::size_t v = 0; v < mesh.vertexCount(); v += 997, ++compared) {
        stateDiffers += cpuFit.state[v] != gpuFit.state[v];
        float scale = 1e-6f;
        for (int k = 0; k < 12; ++k) scale = std::max(scale, std::abs(cpuFit.coefficients[v][k]));
        for (int k = 0; k < 12; ++k)
            worst = std::max(worst, static_cast<double>(std::abs(cpuFit.coefficients[v][k] - gpuFit.coefficients[v][k]) / scale));
    }
    const json out = {{"vertices", mesh.vertexCount()},
                      {"photos", photos},
                      {"samples", store.keptCount()},
                      {"store_bytes", store.memoryBytes()},
                      {"device", context.info().describe()},
                      {"memory_budget_bytes", a.memoryBudget ? a.memoryBudget : context.info().defaultMemoryBudget()},
                      {"moment_chunks", gpuMoments->lastChunks()},
                      {"moment_chunk_vertices", gpuMoments->lastChunkVertices()},
                      {"fit_chunk_vertices", gpuFitter->lastChunkVertices()},
                      {"gpu_seconds", gpuSeconds},
                      {"gpu_moment_seconds", gpuMomentSeconds},
                      {"cpu_seconds", cpuSeconds},
                      {"compared_vertices", compared},
                      {"state_differs", stateDiffers},
                      {"max_relative_coefficient_difference", worst},
                      {"prepare_seconds", prepare}};
    if (!a.json)
        std::printf("%zu vertices × %d photos (%zu samples, %.1f GB store) on %s:\n"
                    "  GPU full refit %.2f s (moments %.2f s in %zu chunks of %zu vertices; fit in chunks of %zu)\n"
                    "  CPU full refit %.2f s; GPU %.1f× the CPU's speed\n"
                    "  %zu vertices compared: %zu states differ, largest coefficient difference %.2g (relative)\n",
                    mesh.vertexCount(), photos, store.keptCount(), store.memoryBytes() / 1e9, context.info().describe().c_str(),
                    gpuSeconds, gpuMomentSeconds, gpuMoments->lastChunks(), gpuMoments->lastChunkVertices(),
                    gpuFitter->lastChunkVertices(), cpuSeconds, cpuSeconds / gpuSeconds, compared, stateDiffers, worst);
    return out;
}

}  // namespace relume::cli
