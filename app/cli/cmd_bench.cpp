// `relume bench`: the figures the foundation promises, measured. Accuracy: synthetic scenes with an
// exact cubic and a Lambert + GGX material, and real RTI sets, each run through the real pipeline.
// Speed (Google Benchmark): full refit, add-one-photo refit and projection of a photo, at the
// issue's sizes (1M vertices, 114 photos, 24 MP) or smaller with --quick.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <iomanip>
#include <optional>
#include <random>

#include "calib/highlight.h"
#include "calib/sphere_light.h"
#include "calib/sphere_outline.h"
#include "cli_common.h"
#include "cmd_bench_align.h"
#include "cmd_bench_guide.h"
#include "cmd_bench_rti.h"
#include "cmd_bench_scale.h"
#include "fit/basis_fitter.h"
#include "fit/fitter.h"
#include "fit/gpu_basis_fitter.h"
#include "fit/gpu_fitter.h"
#include "io/mesh_io.h"
#include "model/light.h"
#include "pipeline/experiments.h"
#include "render/gpu_relight_renderer.h"
#include "samples/gpu_moments.h"
#include "samples/gpu_normal_equations.h"
#include "samples/gpu_projection.h"
#include "samples/moments.h"
#include "samples/basis_learning.h"
#include "samples/normal_equations.h"
#include "samples/projection.h"
#include "samples/propagation.h"
#include "suggest/next_light.h"
#include "synth/acquisition.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct BenchArgs {
    bool quick = false, json = false;
    std::string only, work;
    int starts = 0;
    std::vector<int> photos;
    std::string scene, region, against;
    std::vector<std::string> items;
    int maxPhotos = 0;
    std::string lamp;  // guide: dome, hand, or both (empty)
};

// Collects the runs while printing them as usual.
class RecordingReporter : public benchmark::ConsoleReporter {
public:
    explicit RecordingReporter(bool print) : m_print(print) {}
    bool ReportContext(const Context& c) override { return m_print ? ConsoleReporter::ReportContext(c) : true; }
    void ReportRuns(const std::vector<Run>& runs) override {
        for (const auto& r : runs)
            records.push_back({{"name", r.benchmark_name()},
                               {"seconds", r.GetAdjustedRealTime() / 1e3},
                               {"iterations", r.iterations}});
        if (m_print) ConsoleReporter::ReportRuns(runs);
    }
    json records = json::array();

private:
    bool m_print;
};

struct SpeedWorkload {
    model::Mesh mesh;
    samples::SampleStore store;
    samples::PhotoSamples extraPhoto;
    model::Camera camera;
    cv::Mat photo;
    Eigen::Vector3d light;
};

samples::PhotoSamples allVerticesPhoto(const model::Mesh& mesh, int id, const Eigen::Vector3f& center,
                                       const Eigen::Vector3f& light, std::mt19937& rng) {
    samples::PhotoSamples p(id, mesh.vertexCount(), center, light);
    std::uniform_int_distribution<int> value(2000, 60000);
    for (std::uint32_t v = 0; v < mesh.vertexCount(); ++v)
        p.append(v, {static_cast<std::uint16_t>(value(rng)), static_cast<std::uint16_t>(value(rng)),
                     static_cast<std::uint16_t>(value(rng))});
    p.finish();
    return p;
}

std::unique_ptr<SpeedWorkload> makeSpeedWorkload(int gridSide, int photos, int photoWidth, int photoHeight) {
    auto w = std::make_unique<SpeedWorkload>();
    w->mesh = synth::makeWavyGrid(gridSide, gridSide);
    w->store = samples::SampleStore(w->mesh.vertexCount());
    std::mt19937 rng(7);
    const auto lights = synth::hemisphereLights(photos + 1, 15, 85, 0.0, 3);
    const Eigen::Vector3f center(0, 0, 4);
    for (int i = 0; i < photos; ++i)
        w->store.add(allVerticesPhoto(w->mesh, i + 1, center, lights[i].cast<float>(), rng));
    w->extraPhoto = allVerticesPhoto(w->mesh, photos + 1, center, lights[photos].cast<float>(), rng);
    w->camera = synth::frameMesh(w->mesh, {0, 0, 1}, {0, 1, 0}, photoWidth, photoHeight, 40, 0.9);
    w->light = model::lpToWorld(Eigen::Vector3d(0.3, 0.4, 0.87).normalized(), w->camera);
    w->photo = cv::Mat(photoHeight, photoWidth, CV_32FC3);
    cv::randu(w->photo, cv::Scalar::all(0.05), cv::Scalar::all(0.9));
    return w;
}

json runSpeed(const BenchArgs& a, const GlobalOptions& g) {
    const int side = a.quick ? 317 : 1000;
    const int photos = a.quick ? 20 : 114;
    const int pw = a.quick ? 2000 : 6000, ph = a.quick ? 1500 : 4000;
    std::cerr << "preparing the speed workload: " << side * side << " vertices, " << photos
              << " photos with every sample kept, a " << pw << "×" << ph << " photo…" << std::endl;
    auto w = makeSpeedWorkload(side, photos, pw, ph);
    const int threads = Job({}, nullptr, g.threads).threads();
    const auto model = model::ReflectanceModel::CosCubic;
    auto moments = std::make_shared<samples::Moments>(samples::Moments::build(model, w->mesh, w->store, threads));

    const std::string sizes = std::to_string(w->mesh.vertexCount()) + "v";
    // As in a running session: the moments and the fit result keep their storage between refits.
    auto rebuilt = std::make_shared<samples::Moments>(*moments);
    auto fitted = std::make_shared<fit::FitResult>(fit::fitVertices(*moments, {}, Job({}, nullptr, threads)));
    benchmark::RegisterBenchmark(("full_refit/" + sizes + "/" + std::to_string(photos) + "photos").c_str(),
                                 [&, rebuilt, fitted](benchmark::State& st) {
                                     for (auto _ : st) {
                                         rebuilt->rebuild(model, w->mesh, w->store, threads);
                                         fit::fitVertices(*rebuilt, {}, Job({}, nullptr, threads), *fitted);
                                         benchmark::DoNotOptimize(fitted->coefficients.data());
                                     }
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(3);
    // The per-vertex fit alone (moments given), on the CPU and, with a GPU device, on the GPU:
    // the same workload in one run, and the ratio.
    auto device = openDevice(g);
    std::optional<fit::GpuFitter> gpuFitter;
    std::optional<samples::GpuMoments> gpuMoments;
    std::optional<samples::GpuProjector> gpuProjector;
    std::optional<render::GpuRelightRenderer> gpuRenderer;
    std::optional<suggest::GpuScorer> gpuScorer;
    std::optional<fit::GpuBasisFitter> gpuBasisFitter;
    std::optional<samples::GpuNormalEquations> gpuEquations;
    if (device && device->context) {
        auto f = fit::GpuFitter::create(*device->context);
        auto m = samples::GpuMoments::create(*device->context);
        auto p = samples::GpuProjector::create(*device->context);
        auto r = render::GpuRelightRenderer::create(*device->context);
        auto sc = suggest::GpuScorer::create(*device->context);
        auto bf = fit::GpuBasisFitter::create(*device->context);
        auto ne = samples::GpuNormalEquations::create(*device->context);
        if (f && m && p && r && sc && bf && ne) {
            gpuBasisFitter.emplace(std::move(*bf));
            gpuEquations.emplace(std::move(*ne));
            gpuScorer.emplace(std::move(*sc));
            gpuFitter.emplace(std::move(*f));
            gpuMoments.emplace(std::move(*m));
            gpuProjector.emplace(std::move(*p));
            gpuRenderer.emplace(std::move(*r));
        } else {
            std::cerr << "relume: warning: the GPU is not benchmarked: "
                      << (!f ? f.error() : !m ? m.error() : !p ? p.error() : !r ? r.error() : !sc ? sc.error() : !bf ? bf.error() : ne.error()).message
                      << std::endl;
        }
    }
    const std::string fitName = "fit_from_moments/" + sizes;
    benchmark::RegisterBenchmark((fitName + "/cpu").c_str(),
                                 [&, fitted](benchmark::State& st) {
                                     for (auto _ : st) {
                                         fit::fitVertices(*moments, {}, Job({}, nullptr, threads), *fitted);
                                         benchmark::DoNotOptimize(fitted->coefficients.data());
                                     }
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(3);
    auto gpuFitted = std::make_shared<fit::FitResult>();
    const std::string refitName = "full_refit/" + sizes + "/" + std::to_string(photos) + "photos";
    if (gpuFitter) {
        fit::GpuFitOptions gpuOptions;
        gpuOptions.memoryBudget = g.gpuMemoryBudgetMiB << 20;
        samples::GpuMomentsOptions momentOptions;
        momentOptions.memoryBudget = gpuOptions.memoryBudget;
        auto gpuRebuilt = std::make_shared<samples::Moments>();
        benchmark::RegisterBenchmark((refitName + "/gpu").c_str(),
                                     [&, gpuFitted, gpuRebuilt, gpuOptions, momentOptions](benchmark::State& st) {
                                         for (auto _ : st) {
                                             if (auto r = gpuMoments->build(model, w->mesh, w->store, *gpuRebuilt, momentOptions); !r)
                                                 st.SkipWithError(r.error().message.c_str());
                                             if (auto r = gpuFitter->fit(*gpuRebuilt, {}, *gpuFitted, gpuOptions); !r)
                                                 st.SkipWithError(r.error().message.c_str());
                                             benchmark::DoNotOptimize(gpuFitted->coefficients.data());
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(3);
        benchmark::RegisterBenchmark((fitName + "/gpu").c_str(),
                                     [&, gpuFitted, gpuOptions](benchmark::State& st) {
                                         for (auto _ : st) {
                                             if (auto r = gpuFitter->fit(*moments, {}, *gpuFitted, gpuOptions); !r)
                                                 st.SkipWithError(r.error().message.c_str());
                                             benchmark::DoNotOptimize(gpuFitted->coefficients.data());
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(3);
    }
    // One next-light suggestion for the workload's view: votes, 10 simulated shadow maps; the light
    // measure, whose scoring has a GPU twin (the default coverage measure scores on the CPU, below).
    const std::string suggestName = "suggest/" + sizes + "/" + std::to_string(photos) + "photos";
    const auto suggestOnce = [&](benchmark::State& st, const suggest::SuggestOptions& options, suggest::GpuScorer* scorer) {
        for (auto _ : st) {
            auto r = suggest::suggestLights(w->mesh, w->store, w->camera, options, std::nullopt, Job({}, nullptr, threads),
                                            scorer);
            if (!r) st.SkipWithError(r.error().message.c_str());
            else benchmark::DoNotOptimize(r->ranked.data());
        }
    };
    for (const bool onGpu : {false, true}) {
        if (onGpu && !gpuScorer) break;
        benchmark::RegisterBenchmark((suggestName + (onGpu ? "/gpu" : "/cpu")).c_str(),
                                     [&, onGpu](benchmark::State& st) {
                                         suggestOnce(st, {}, onGpu ? &*gpuScorer : nullptr);
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(2);
    }
    // The default coverage measure (the spread candidates ranked without shadows first, the best 10
    // simulated), on the CPU.
    benchmark::RegisterBenchmark(("suggest_coverage/" + sizes + "/" + std::to_string(photos) + "photos/cpu").c_str(),
                                 [&](benchmark::State& st) {
                                     suggest::SuggestOptions coverage;
                                     coverage.measure = suggest::SuggestMeasure::Coverage;
                                     suggestOnce(st, coverage, nullptr);
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(2);
    // The same with METHOD's θ measure (suggest --measure reflection), on the CPU.
    benchmark::RegisterBenchmark(("suggest_reflection/" + sizes + "/" + std::to_string(photos) + "photos/cpu").c_str(),
                                 [&](benchmark::State& st) {
                                     suggest::SuggestOptions paper;
                                     paper.measure = suggest::SuggestMeasure::Reflection;
                                     suggestOnce(st, paper, nullptr);
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(2);
    const std::string addName = "add_photo_refit/" + sizes;
    benchmark::RegisterBenchmark(addName.c_str(),
                                 [&, fitted](benchmark::State& st) {
                                     for (auto _ : st) {
                                         moments->add(w->mesh, w->extraPhoto, threads);
                                         fit::fitVertices(*moments, {}, Job({}, nullptr, threads), *fitted);
                                         benchmark::DoNotOptimize(fitted->coefficients.data());
                                     }
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(5);
    // The session's ingest on the GPU: the photo's samples added to the moments there (the
    // moments go up and come back, samples/gpu_moments.h), then the fit there.
    if (gpuFitter) {
        fit::GpuFitOptions gpuOptions;
        gpuOptions.memoryBudget = g.gpuMemoryBudgetMiB << 20;
        samples::GpuMomentsOptions momentOptions;
        momentOptions.memoryBudget = gpuOptions.memoryBudget;
        auto added = std::make_shared<samples::Moments>(*moments);
        benchmark::RegisterBenchmark((addName + "/gpu").c_str(),
                                     [&, added, gpuFitted, gpuOptions, momentOptions](benchmark::State& st) {
                                         for (auto _ : st) {
                                             if (auto r = gpuMoments->add(w->mesh, w->extraPhoto, +1.0, *added, momentOptions); !r)
                                                 st.SkipWithError(r.error().message.c_str());
                                             if (auto r = gpuFitter->fit(*added, {}, *gpuFitted, gpuOptions); !r)
                                                 st.SkipWithError(r.error().message.c_str());
                                             benchmark::DoNotOptimize(gpuFitted->coefficients.data());
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(5);
    }
    // The same for every other model (general normal equations, fit/basis_fitter.h): one photo
    // added to equations that already hold 20 photos, then the refit of every vertex.
    for (const auto m : model::allModels()) {
        if (model::isPolynomial(m)) continue;  // the moments' add_photo_refit above
        const std::string name = "add_photo_refit/" + std::string(model::modelName(m)) + "/" + sizes;
        benchmark::RegisterBenchmark(name.c_str(), [&, m](benchmark::State& st) {
            samples::SampleStore first(w->mesh.vertexCount());
            for (std::size_t i = 0; i < std::min<std::size_t>(20, w->store.photos().size()); ++i)
                first.add(w->store.photos()[i]);
            samples::NormalEquations eq;
            eq.rebuild(m, model::FitDomain::Srgb, w->mesh, first, threads);
            fit::FitResult r;
            for (auto _ : st) {
                eq.add(w->mesh, w->extraPhoto, threads);
                fit::fitVertices(eq, {}, Job({}, nullptr, threads), r);
                benchmark::DoNotOptimize(r.coefficients.data());
            }
            st.counters["bytes_per_vertex"] = static_cast<double>(eq.memoryBytes()) / w->mesh.vertexCount();
        })->Unit(benchmark::kMillisecond)->Iterations(3);
    }
    // The same for hsh2 on the GPU (GpuNormalEquations::add, then the GPU's basis fit).
    const std::string basisAddName = "add_photo_refit/hsh2/" + sizes;
    if (gpuEquations && gpuBasisFitter) {
        fit::GpuFitOptions gpuOptions;
        gpuOptions.memoryBudget = g.gpuMemoryBudgetMiB << 20;
        samples::GpuMomentsOptions equationOptions;
        equationOptions.memoryBudget = gpuOptions.memoryBudget;
        benchmark::RegisterBenchmark((basisAddName + "/gpu").c_str(), [&, gpuOptions, equationOptions](benchmark::State& st) {
            samples::SampleStore first(w->mesh.vertexCount());
            for (std::size_t i = 0; i < std::min<std::size_t>(20, w->store.photos().size()); ++i)
                first.add(w->store.photos()[i]);
            samples::NormalEquations eq;
            eq.rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, w->mesh, first, threads);
            fit::FitResult r;
            for (auto _ : st) {
                if (auto e = gpuEquations->add(w->mesh, w->extraPhoto, +1.0, eq, equationOptions); !e)
                    st.SkipWithError(e.error().message.c_str());
                if (auto f = gpuBasisFitter->fit(eq, {}, r, gpuOptions); !f) st.SkipWithError(f.error().message.c_str());
                benchmark::DoNotOptimize(r.coefficients.data());
            }
        })->Unit(benchmark::kMillisecond)->Iterations(3);
    }
    // Learning the learned model's basis (samples/basis_learning.h) from the first 20 photos:
    // the fixed cost that model adds to a rebuild of its normal equations.
    benchmark::RegisterBenchmark(("learn_basis/" + sizes).c_str(), [&](benchmark::State& st) {
        samples::SampleStore first(w->mesh.vertexCount());
        for (std::size_t i = 0; i < std::min<std::size_t>(20, w->store.photos().size()); ++i)
            first.add(w->store.photos()[i]);
        for (auto _ : st) {
            const auto basis = samples::learnBasis(w->mesh, first, model::FitDomain::Srgb, {}, threads);
            benchmark::DoNotOptimize(basis.values.data());
        }
    })->Unit(benchmark::kMillisecond)->Iterations(3);
    // The per-vertex fit of the largest basis model (hsh2, 27 floats) from its normal equations
    // (20 photos), on the CPU and, with a GPU device, on the GPU.
    const std::string basisFitName = "fit_basis/hsh2/" + sizes;
    auto basisEquations = std::make_shared<samples::NormalEquations>();
    {
        samples::SampleStore first(w->mesh.vertexCount());
        for (std::size_t i = 0; i < std::min<std::size_t>(20, w->store.photos().size()); ++i) first.add(w->store.photos()[i]);
        basisEquations->rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, w->mesh, first, threads);
    }
    for (const bool onGpu : {false, true}) {
        if (onGpu && !gpuBasisFitter) break;
        fit::GpuFitOptions gpuOptions;
        gpuOptions.memoryBudget = g.gpuMemoryBudgetMiB << 20;
        benchmark::RegisterBenchmark((basisFitName + (onGpu ? "/gpu" : "/cpu")).c_str(),
                                     [&, basisEquations, onGpu, gpuOptions](benchmark::State& st) {
                                         fit::FitResult r;
                                         for (auto _ : st) {
                                             if (!onGpu) fit::fitVertices(*basisEquations, {}, Job({}, nullptr, threads), r);
                                             else if (auto f = gpuBasisFitter->fit(*basisEquations, {}, r, gpuOptions); !f)
                                                 st.SkipWithError(f.error().message.c_str());
                                             benchmark::DoNotOptimize(r.coefficients.data());
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(3);
    }
    // The rebuild of hsh2's normal equations from 20 photos (a change of model, a reopened
    // project), on the CPU and, with a GPU device, on the GPU.
    const std::string rebuildName = "rebuild_basis/hsh2/" + sizes;
    for (const bool onGpu : {false, true}) {
        if (onGpu && !gpuEquations) break;
        samples::GpuMomentsOptions equationOptions;
        equationOptions.memoryBudget = g.gpuMemoryBudgetMiB << 20;
        benchmark::RegisterBenchmark((rebuildName + (onGpu ? "/gpu" : "/cpu")).c_str(),
                                     [&, onGpu, equationOptions](benchmark::State& st) {
                                         samples::SampleStore first(w->mesh.vertexCount());
                                         for (std::size_t i = 0; i < std::min<std::size_t>(20, w->store.photos().size()); ++i)
                                             first.add(w->store.photos()[i]);
                                         samples::NormalEquations eq;
                                         for (auto _ : st) {
                                             if (!onGpu) eq.rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, w->mesh, first, threads);
                                             else if (auto e = gpuEquations->build(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb,
                                                                                    w->mesh, first, eq, equationOptions); !e)
                                                 st.SkipWithError(e.error().message.c_str());
                                             benchmark::DoNotOptimize(eq.row(0));
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(3);
    }
    // Propagation on the workload with a fifth of the vertices in "folds" (bands of grid columns)
    // that keep a sample from only a third of the photos: the pass that lends them samples and
    // the refit with the borrowed samples in.
    auto folded = std::make_shared<samples::SampleStore>(w->mesh.vertexCount());
    for (const auto& photo : w->store.photos()) {
        samples::PhotoSamples ps(photo.photoId(), photo.vertexCount(), photo.cameraCenter(), photo.light());
        samples::forEachKept(photo, 0, photo.vertexCount(), [&](std::uint32_t v, std::size_t i) {
            const bool inFold = (v % static_cast<std::uint32_t>(side)) % 50 < 10;
            if (!inFold || (v * 2654435761u + static_cast<std::uint32_t>(photo.photoId()) * 40503u) % 3 == 0)
                ps.append(v, photo.rgb()[i]);
        });
        ps.finish();
        folded->add(std::move(ps));
    }
    benchmark::RegisterBenchmark(("propagate_refit/" + sizes + "/" + std::to_string(photos) + "photos").c_str(),
                                 [&, folded, fitted](benchmark::State& st) {
                                     const auto rings = model::vertexRings(w->mesh);
                                     const std::vector<bool> seen(w->mesh.vertexCount(), true);
                                     const std::vector<const std::vector<bool>*> sees(folded->photos().size(), &seen);
                                     auto m = samples::Moments::build(model, w->mesh, *folded, threads);
                                     for (auto _ : st) {
                                         const auto pr = samples::propagateSamples(w->mesh, rings, *folded, sees, {}, 0.05f,
                                                                                   Job({}, nullptr, threads));
                                         m.addBorrowed(w->mesh, *folded, pr, +1.0, threads);
                                         fit::fitVertices(m, {}, Job({}, nullptr, threads), *fitted);
                                         m.addBorrowed(w->mesh, *folded, pr, -1.0, threads);
                                         st.counters["receivers"] = static_cast<double>(pr.receivers);
                                         st.counters["borrowed"] = static_cast<double>(pr.samples);
                                         st.counters["passes"] = pr.iterations;
                                     }
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(2);
    const std::string projectName = "project_photo/" + sizes + "/" + std::to_string(pw * ph / 1000000) + "MP";
    benchmark::RegisterBenchmark((projectName + "/cpu").c_str(),
                                 [&](benchmark::State& st) {
                                     samples::ProjectionOptions o;
                                     for (auto _ : st) {
                                         auto s = samples::projectPhoto(w->mesh, w->camera, w->light, w->photo, 1, o,
                                                                        Job({}, nullptr, threads));
                                         benchmark::DoNotOptimize(s->keptCount());
                                     }
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(3);
    if (gpuProjector)  // the photo and the mesh upload count: a new photo arrives each time
        benchmark::RegisterBenchmark((projectName + "/gpu").c_str(),
                                     [&](benchmark::State& st) {
                                         samples::ProjectionOptions o;
                                         for (auto _ : st) {
                                             auto s = gpuProjector->project(w->mesh, w->camera, w->light, w->photo, 1, o);
                                             if (!s) st.SkipWithError(s.error().message.c_str());
                                             else benchmark::DoNotOptimize(s->keptCount());
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(3);
    // Relighting the fitted model from the workload's camera (its photo size), shadow map included.
    const std::string renderName = "render_relit/" + sizes + "/" + std::to_string(pw * ph / 1000000) + "MP";
    benchmark::RegisterBenchmark((renderName + "/cpu").c_str(),
                                 [&, fitted](benchmark::State& st) {
                                     for (auto _ : st) {
                                         auto r = render::renderRelit(w->mesh, *fitted, w->camera, w->light, {},
                                                                      Job({}, nullptr, threads));
                                         benchmark::DoNotOptimize(r.rgba.data);
                                     }
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(2);
    if (gpuRenderer)
        benchmark::RegisterBenchmark((renderName + "/gpu").c_str(),
                                     [&, fitted](benchmark::State& st) {
                                         for (auto _ : st) {
                                             auto r = gpuRenderer->render(w->mesh, *fitted, w->camera, w->light);
                                             if (!r) st.SkipWithError(r.error().message.c_str());
                                             else benchmark::DoNotOptimize(r->rgba.data);
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(2);
    // Chrome sphere: the outline on a whole photo, then highlight + direction per photo.
    const model::Camera sphereCamera =
        synth::lookAtCamera({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, pw, ph, 40);
    synth::SyntheticPhotoOptions sphereOptions;
    sphereOptions.sphere = synth::Sphere{{0.8, -0.5, 10}, 0.25};  // about 6 % of the width, off-axis
    sphereOptions.sphereSamples = 2;
    const synth::CoefficientMaterial nothingMaterial(model::ReflectanceModel::Cubic, {});
    const cv::Mat spherePhoto = synth::renderSyntheticPhoto(model::Mesh{}, nothingMaterial, sphereCamera,
                                                            Eigen::Vector3d(0.2, 0.3, -0.93).normalized(), sphereOptions);
    const auto outlines = calib::detectSpheres(spherePhoto);
    benchmark::RegisterBenchmark(("sphere_outline/" + std::to_string(pw * ph / 1000000) + "MP").c_str(),
                                 [&](benchmark::State& st) {
                                     for (auto _ : st) benchmark::DoNotOptimize(calib::detectSpheres(spherePhoto));
                                 })
        ->Unit(benchmark::kMillisecond)->Iterations(3);
    if (outlines)
        benchmark::RegisterBenchmark(("highlight_and_direction/" + std::to_string(pw * ph / 1000000) + "MP").c_str(),
                                     [&](benchmark::State& st) {
                                         for (auto _ : st) {
                                             const auto h = calib::detectHighlight(spherePhoto, outlines->front());
                                             benchmark::DoNotOptimize(
                                                 calib::lightFromHighlight(h.pixel, outlines->front(), sphereCamera));
                                         }
                                     })
            ->Unit(benchmark::kMillisecond)->Iterations(20);
    RecordingReporter reporter(!a.json);
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::ClearRegisteredBenchmarks();

    // Memory of the sample store, split into its per-sample and per-vertex parts.
    const double samplesKept = static_cast<double>(w->store.keptCount());
    const double perSample = sizeof(samples::Rgb16);
    const double perVertex = (static_cast<double>(w->store.memoryBytes()) - samplesKept * perSample) /
                             static_cast<double>(w->mesh.vertexCount());
    json memory = {{"samples", w->store.keptCount()},
                   {"store_bytes", w->store.memoryBytes()},
                   {"bytes_per_sample", perSample},
                   {"store_bytes_per_vertex", perVertex},
                   {"moment_bytes_per_vertex", sizeof(samples::VertexMoments) + sizeof(std::uint32_t)}};
    if (!a.json)
        std::cout << std::fixed << std::setprecision(2) << "sample store: " << w->store.memoryBytes() / 1e6
                  << " MB for " << w->store.keptCount() << " samples = " << perSample << " B/sample + "
                  << perVertex << " B/vertex (bit index for " << photos << " photos); moments "
                  << memory["moment_bytes_per_vertex"].get<std::size_t>() << " B/vertex\n";
    json gpu = nullptr;
    if (gpuFitter) {
        // Google Benchmark appends "/iterations:N" to the names.
        auto seconds = [&](const std::string& prefix, bool gpuRun) {
            for (const auto& r : reporter.records) {
                const std::string name = r["name"];
                if (name.starts_with(prefix) && (name.find("/gpu") != std::string::npos) == gpuRun)
                    return r["seconds"].get<double>();
            }
            return 0.0;
        };
        const double fitCpu = seconds(fitName, false), fitGpu = seconds(fitName, true);
        const double refitCpu = seconds(refitName, false), refitGpu = seconds(refitName, true);
        const double projectCpu = seconds(projectName, false), projectGpu = seconds(projectName, true);
        const double renderCpu = seconds(renderName, false), renderGpu = seconds(renderName, true);
        const double suggestCpu = seconds(suggestName, false), suggestGpu = seconds(suggestName, true);
        const double basisCpu = seconds(basisFitName, false), basisGpu = seconds(basisFitName, true);
        const double rebuildCpu = seconds(rebuildName, false), rebuildGpu = seconds(rebuildName, true);
        const double addCpu = seconds(addName, false), addGpu = seconds(addName, true);
        const double basisAddCpu = seconds(basisAddName, false), basisAddGpu = seconds(basisAddName, true);
        gpu = {{"device", device->description},
               {"basis_fit_cpu_seconds", basisCpu}, {"basis_fit_gpu_seconds", basisGpu},
               {"basis_fit_speedup", basisGpu > 0 ? basisCpu / basisGpu : 0.0},
               {"basis_rebuild_cpu_seconds", rebuildCpu}, {"basis_rebuild_gpu_seconds", rebuildGpu},
               {"basis_rebuild_speedup", rebuildGpu > 0 ? rebuildCpu / rebuildGpu : 0.0},
               {"suggest_cpu_seconds", suggestCpu}, {"suggest_gpu_seconds", suggestGpu},
               {"suggest_speedup", suggestGpu > 0 ? suggestCpu / suggestGpu : 0.0},
               {"render_cpu_seconds", renderCpu}, {"render_gpu_seconds", renderGpu},
               {"render_speedup", renderGpu > 0 ? renderCpu / renderGpu : 0.0},
               {"project_cpu_seconds", projectCpu}, {"project_gpu_seconds", projectGpu},
               {"project_speedup", projectGpu > 0 ? projectCpu / projectGpu : 0.0},
               {"fit_cpu_seconds", fitCpu}, {"fit_gpu_seconds", fitGpu},
               {"fit_speedup", fitGpu > 0 ? fitCpu / fitGpu : 0.0},
               {"full_refit_cpu_seconds", refitCpu}, {"full_refit_gpu_seconds", refitGpu},
               {"full_refit_speedup", refitGpu > 0 ? refitCpu / refitGpu : 0.0},
               {"add_photo_refit_cpu_seconds", addCpu}, {"add_photo_refit_gpu_seconds", addGpu},
               {"add_photo_refit_speedup", addGpu > 0 ? addCpu / addGpu : 0.0},
               {"basis_add_photo_refit_cpu_seconds", basisAddCpu}, {"basis_add_photo_refit_gpu_seconds", basisAddGpu},
               {"basis_add_photo_refit_speedup", basisAddGpu > 0 ? basisAddCpu / basisAddGpu : 0.0}};
        if (!a.json)
            std::cout << std::fixed << std::setprecision(2) << "on " << device->description << ":\n"
                      << "  fit from moments: CPU " << fitCpu * 1e3 << " ms, GPU " << fitGpu * 1e3 << " ms, GPU "
                      << fitCpu / fitGpu << "× the CPU's speed\n"
                      << "  full refit (moments + fit): CPU " << refitCpu * 1e3 << " ms, GPU " << refitGpu * 1e3
                      << " ms, GPU " << refitCpu / refitGpu << "× the CPU's speed\n"
                      << "  add a photo and refit: CPU " << addCpu * 1e3 << " ms, GPU " << addGpu * 1e3 << " ms, GPU "
                      << addCpu / addGpu << "× the CPU's speed\n"
                      << "  add a photo to hsh2 and refit: CPU " << basisAddCpu * 1e3 << " ms, GPU " << basisAddGpu * 1e3
                      << " ms, GPU " << basisAddCpu / basisAddGpu << "× the CPU's speed\n"
                      << "  project a photo: CPU " << projectCpu * 1e3 << " ms, GPU " << projectGpu * 1e3 << " ms, GPU "
                      << projectCpu / projectGpu << "× the CPU's speed\n"
                      << "  relight a frame: CPU " << renderCpu * 1e3 << " ms, GPU " << renderGpu * 1e3 << " ms, GPU "
                      << renderCpu / renderGpu << "× the CPU's speed\n"
                      << "  fit hsh2 from its normal equations: CPU " << basisCpu * 1e3 << " ms, GPU " << basisGpu * 1e3
                      << " ms, GPU " << basisCpu / basisGpu << "× the CPU's speed\n"
                      << "  one suggestion (scoring on the GPU): CPU " << suggestCpu * 1e3 << " ms, GPU " << suggestGpu * 1e3
                      << " ms, GPU " << suggestCpu / suggestGpu << "× the CPU's speed\n";
    } else if (!a.json) {
        std::cout << "no GPU in this run (" << (device ? device->notice : device.error().message)
                  << "); `relume bench --only gpu` measures the GPU engine's figures\n";
    }
    return {{"runs", reporter.records}, {"memory", memory}, {"threads", threads}, {"gpu", gpu}};
}

json experimentJson(const pipeline::ExperimentResult& r) {
    json j = {{"name", r.name},
              {"model", r.maxDegree == 0 ? std::string("constant") : std::string(model::modelName(r.model))},
              {"domain", std::string(model::domainName(r.domain))},
              {"auto", r.automatic},
              {"fit_photos", r.fitPhotos},
              {"control_photos", r.controlPhotos},
              {"vertices", r.vertices},
              {"fitted", r.fitted},
              {"under_determined", r.underDetermined},
              {"unobserved", r.unobserved},
              {"control_psnr_srgb", r.meanPsnrSrgb},
              {"control_psnr_linear", r.meanPsnrLinear}};
    if (r.maxCoefficientError >= 0) j["max_coefficient_error"] = r.maxCoefficientError;
    return j;
}

Expected<json> runAccuracy(const BenchArgs& a, const GlobalOptions& g) {
    const fs::path work = a.work.empty() ? fs::temp_directory_path() / "relume-bench" : fs::path(a.work);
    const Job job = makeJob(g);
    json out = json::array();
    auto print = [&](const pipeline::ExperimentResult& r) {
        out.push_back(experimentJson(r));
        if (a.json) return;
        const std::string label = (r.automatic ? "auto: " : "") + out.back()["model"].get<std::string>() + "/" +
                                  std::string(model::domainName(r.domain));
        std::cout << std::fixed << std::setprecision(2) << std::left << std::setw(22) << r.name << std::setw(22)
                  << label << " photos " << r.fitPhotos << "+" << r.controlPhotos
                  << "  fitted " << r.fitted << "/" << r.vertices << "  control PSNR " << r.meanPsnrSrgb
                  << " dB sRGB, " << r.meanPsnrLinear << " dB linear";
        if (r.maxCoefficientError >= 0)
            std::cout << std::scientific << std::setprecision(2) << "  max |Δc| " << r.maxCoefficientError;
        std::cout << std::defaultfloat << std::endl;
    };

    // 1. Exact cubic material on a smooth sphere, 16-bit photos: the fit must recover it.
    {
        const auto mesh = synth::makeIcosphere(a.quick ? 4 : 5);
        const auto material = synth::CoefficientMaterial::smooth(mesh, model::ReflectanceModel::Cubic);
        pipeline::SyntheticExperiment e{"exact-cubic-sphere", &mesh, &material, {}};
        e.spec.width = e.spec.height = a.quick ? 512 : 768;
        e.spec.sixteenBit = true;
        e.spec.chromeSphere = false;
        e.spec.photo.analyticObject = synth::Sphere{Eigen::Vector3d::Zero(), 1.0};
        e.spec.minElevationDeg = 5;
        auto r = pipeline::runSyntheticExperiment(work / "exact", e, model::ReflectanceModel::Cubic, {}, job);
        if (!r) return std::unexpected(r.error());
        print(*r);
    }
    // 2. Lambert + GGX bunny, 40 photos, 8-bit sRGB with a chrome sphere: both models and the
    //    per-vertex constant (mean colour) baseline.
    {
        auto loaded = io::loadMesh(sharedDataFolder() / "meshes/bunny/bun_zipper_res2.ply");
        if (!loaded) return std::unexpected(loaded.error());
        const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
        pipeline::SyntheticExperiment e{"lambert-ggx-bunny", &loaded->mesh, &material, {}};
        e.spec.fitLights = 40;
        e.spec.controlLights = 6;
        struct Variant { model::ReflectanceModel m; int degree; bool automatic; };
        for (const Variant v : {Variant{model::ReflectanceModel::CosCubic, 3, false}, Variant{model::ReflectanceModel::Cubic, 3, false},
                                Variant{model::ReflectanceModel::Cubic, 0, false},
                                Variant{model::ReflectanceModel::CosCubic, 3, true}}) {
            fit::FitOptions fo;
            fo.maxDegree = v.degree;
            e.autoModel = v.automatic;
            auto r = pipeline::runSyntheticExperiment(work / "ggx", e, v.m, fo, job);
            if (!r) return std::unexpected(r.error());
            print(*r);
        }
    }
    // 3. Real RTI sets: relief by photometric stereo, every 8th photo held out.
    const std::vector<std::string> items = a.quick ? std::vector<std::string>{"item3"}
                                                   : std::vector<std::string>{"item1", "item2", "item3", "item5",
                                                                              "item6", "item8", "item9", "item12"};
    for (const auto& item : items) {
        for (const auto m : {model::ReflectanceModel::CosCubic, model::ReflectanceModel::Cubic}) {
            auto r = pipeline::runRtiExperiment(work / ("rti-" + item), sharedDataFolder() / "realrti" / item, m, 8, {}, job);
            if (!r) return std::unexpected(r.error());
            print(*r);
        }
    }
    std::error_code ec;
    if (a.work.empty()) fs::remove_all(work, ec);
    return out;
}

// The device for a bench part that measures the GPU engine; refused without a GPU.
Expected<pipeline::ComputeDevice> openGpuFor(const std::string& part, const GlobalOptions& g) {
    auto device = openDevice(g);
    if (!device) return std::unexpected(device.error());
    if (!device->context)
        return fail("bench --only " + part + " measures the GPU engine and needs a GPU (" +
                    (device->notice.empty() ? std::string("none was asked for") : device->notice) +
                    "); run it with --device gpu");
    return device;
}

Status runScale(const BenchArgs& a, const GlobalOptions& g, json& result) {
    auto device = openGpuFor("scale", g);
    if (!device) return std::unexpected(device.error());
    if (!a.json) std::cout << "== the GPU engine out of core (full refit by vertex chunks) ==\n";
    ScaleBenchArgs args{a.quick, a.json, g.gpuMemoryBudgetMiB << 20};
    auto scale = runScaleBench(args, *device->context, makeJob(g));
    if (!scale) return std::unexpected(scale.error());
    result["scale"] = *scale;
    return {};
}

// `--only gpu`: the GPU engine's figures in one run, the speed workload on both devices, then the
// out-of-core refit. `auto` means the GPU here, even a software one (the figures are the GPU's);
// refused with --device cpu or without a GPU.
Status runGpuFigures(const BenchArgs& a, GlobalOptions g, json& result) {
    if (g.device == "auto") g.device = "gpu";
    if (auto device = openGpuFor("gpu", g); !device) return std::unexpected(device.error());
    if (!a.json) std::cout << "== speed ==\n";
    result["speed"] = runSpeed(a, g);
    if (result["speed"]["gpu"].is_null())
        return fail("bench --only gpu: the GPU stages could not be set up on this device (the warning above says why)");
    return runScale(a, g, result);
}

Status runBench(const BenchArgs& a, const GlobalOptions& g) {
    json result = {{"quick", a.quick}};
    if (a.only == "gpu") {
        if (auto st = runGpuFigures(a, g, result); !st) return st;
        if (a.json) printJson(result);
        return {};
    }
    if (a.only.empty() || a.only == "accuracy") {
        if (!a.json) std::cout << "== accuracy (control photos held out of the fit) ==\n";
        auto acc = runAccuracy(a, g);
        if (!acc) return std::unexpected(acc.error());
        result["accuracy"] = *acc;
    }
    if (a.only.empty() || a.only == "speed") {
        if (!a.json) std::cout << "== speed ==\n";
        result["speed"] = runSpeed(a, g);
    }
    if (a.only.empty() || a.only == "align") {
        if (!a.json) std::cout << "== alignment (random starts refined by mutual information) ==\n";
        auto device = openDevice(g);  // outlives the experiment
        if (!device) return std::unexpected(device.error());
        AlignBenchArgs args{a.quick, a.json, a.starts, a.photos, a.scene, a.region, a.against, sharedDataFolder(),
                            device->context.get()};
        auto align = runAlignmentBench(args, makeJob(g));
        if (!align) return std::unexpected(align.error());
        result["align"] = *align;
    }
    // The guided-acquisition experiments: minutes of work, only when asked for.
    const fs::path work = a.work.empty() ? fs::temp_directory_path() / "relume-bench" : fs::path(a.work);
    const GuideBenchArgs guideArgs{a.quick, a.json, a.scene, a.work.empty() ? fs::current_path() : fs::path(a.work),
                                   work, sharedDataFolder(), a.maxPhotos, a.lamp};
    if (a.only == "guide" || a.only == "propagation") {
        const bool guide = a.only == "guide";
        if (!a.json)
            std::cout << (guide ? "== guided acquisition (the mini-dome experiment) ==\n"
                                : "== sample propagation (fitted without and with) ==\n");
        auto r = guide ? runGuideBench(guideArgs, makeJob(g)) : runPropagationBench(guideArgs, makeJob(g));
        if (!r) return std::unexpected(r.error());
        result[a.only] = *r;
    }
    if (a.only == "scale")  // the GPU out of core: minutes and many GB, only when asked for
        if (auto st = runScale(a, g, result); !st) return st;
    if (a.only == "rti") {  // minutes of work: only when asked for
        if (!a.json) std::cout << "== reflectance models on the real RTI sets (RTI protocol) ==\n";
        RtiBenchArgs args{a.quick, a.json, a.items, work, sharedDataFolder()};
        auto rti = runRtiBench(args, makeJob(g));
        if (!rti) return std::unexpected(rti.error());
        result["rti"] = *rti;
    }
    if (a.json) printJson(result);
    return {};
}

}  // namespace

void addBenchCommand(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto args = std::make_shared<BenchArgs>();
    auto* c = app.add_subcommand("bench", "measure accuracy (synthetic and real RTI), speed (1M vertices, 114 photos, 24 MP) and alignment (sceaux, synthetic)");
    c->add_flag("--quick", args->quick, "smaller workloads (a smoke run of a few seconds)");
    c->add_option("--only", args->only, "run only one part: accuracy, speed, align, guide (the mini-dome\n"
                                        "experiment: minutes; CSV and PNG into --work, else the current folder),\n"
                                        "propagation (fits without and with sample propagation: minutes), or rti\n"
                                        "(every model on the real RTI sets, RTI protocol: minutes), or scale (the GPU\n"
                                        "engine out of core: 10M vertices × 200 photos on the GPU and the CPU, ~16 GB),\n"
                                        "or gpu (the GPU engine's figures in one run: speed, then scale, on the GPU)")
        ->check(CLI::IsMember({"accuracy", "speed", "align", "guide", "propagation", "rti", "scale", "gpu"}));
    c->add_option("--items", args->items, "rti: RealRTI sets to run (default all eight; item3 with --quick)")
        ->delimiter(',');
    c->add_option("--starts", args->starts, "align: random starts per photo (default 20, 3 with --quick)")
        ->check(CLI::PositiveNumber);
    c->add_option("--photos", args->photos, "align: sceaux photo indices 0-6 (default all, 0 with --quick)")
        ->delimiter(',');
    c->add_option("--scene", args->scene, "align: only the synthetic bunny or the real sceaux photos;\n"
                                          "guide, propagation: only the bunny or the dragon")
        ->check(CLI::IsMember({"synthetic", "sceaux", "bunny", "dragon"}));
    c->add_option("--region", args->region, "align: MI region (frame, footprint, overlap; default frame for the bunny, overlap for sceaux)")
        ->check(CLI::IsMember({"frame", "footprint", "overlap"}));
    c->add_option("--against", args->against,
                  "align, sceaux: what each photo is compared with: geometry (renders of the mesh), photos (the\n"
                  "mesh textured by the other photos at their reference cameras) or both (default both)")
        ->check(CLI::IsMember({"geometry", "photos", "both"}));
    c->add_option("--max-photos", args->maxPhotos, "guide: photos per order, start lights included (default 40, at\n"
                                                   "most the dome's 104 lights; more photos, longer runs)")
        ->check(CLI::Range(6, 104));
    c->add_option("--lamp", args->lamp,
                  "guide: the mini-dome (dome: suggestions ranked among the dome's lights), the paper's loop with a\n"
                  "hand-held lamp (hand: free suggestions, the lamp at the nearest of 300 reachable directions, 3° off),\n"
                  "or both (default)")
        ->check(CLI::IsMember({"dome", "hand", "both"}));
    c->add_option("--work", args->work, "keep the experiments' projects in this folder");
    c->add_flag("--json", args->json, "machine-readable output");
    c->callback([args, &g, &code] { code = runCommand([&] { return runBench(*args, g); }); });
}

}  // namespace relume::cli
