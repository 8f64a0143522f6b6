#include "cmd_bench_speed.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <functional>
#include <iterator>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "calib/highlight.h"
#include "calib/sphere_light.h"
#include "calib/sphere_outline.h"
#include "cli_common.h"
#include "fit/basis_fitter.h"
#include "fit/fitter.h"
#include "fit/gpu_basis_fitter.h"
#include "fit/gpu_fitter.h"
#include "model/light.h"
#include "pipeline/compute_engine.h"
#include "render/gpu_relight_renderer.h"
#include "samples/basis_learning.h"
#include "samples/gpu_moments.h"
#include "samples/gpu_normal_equations.h"
#include "samples/gpu_projection.h"
#include "samples/moments.h"
#include "samples/normal_equations.h"
#include "samples/projection.h"
#include "samples/propagation.h"
#include "suggest/next_light.h"
#include "synth/acquisition.h"
#include "synth/materials.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

namespace relume::cli {
using nlohmann::json;

namespace {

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

// ---- The workload -------------------------------------------------------------------------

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

// The photos the general normal equations start from, before one more is added.
constexpr std::size_t kEquationPhotos = 20;

samples::SampleStore firstPhotos(const SpeedWorkload& w) {
    samples::SampleStore first(w.mesh.vertexCount());
    for (std::size_t i = 0; i < std::min<std::size_t>(kEquationPhotos, w.store.photos().size()); ++i)
        first.add(w.store.photos()[i]);
    return first;
}

// The workload with a fifth of the vertices in "folds" (bands of grid columns) that keep a sample
// from only a third of the photos: what propagation lends samples to.
std::shared_ptr<samples::SampleStore> foldedStore(const SpeedWorkload& w, int side) {
    auto folded = std::make_shared<samples::SampleStore>(w.mesh.vertexCount());
    for (const auto& photo : w.store.photos()) {
        samples::PhotoSamples ps(photo.photoId(), photo.vertexCount(), photo.cameraCenter(), photo.light());
        samples::forEachKept(photo, 0, photo.vertexCount(), [&](std::uint32_t v, std::size_t i) {
            const bool inFold = (v % static_cast<std::uint32_t>(side)) % 50 < 10;
            if (!inFold || (v * 2654435761u + static_cast<std::uint32_t>(photo.photoId()) * 40503u) % 3 == 0)
                ps.append(v, photo.rgb()[i]);
        });
        ps.finish();
        folded->add(std::move(ps));
    }
    return folded;
}

// A chrome sphere alone in a photo of the workload's size, and its outlines found there.
struct SphereScene {
    model::Camera camera;
    cv::Mat photo;
    Expected<std::vector<calib::SphereOutline>> outlines;
};

std::shared_ptr<const SphereScene> makeSphereScene(int width, int height) {
    auto s = std::make_shared<SphereScene>();
    s->camera = synth::lookAtCamera({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, width, height, 40);
    synth::SyntheticPhotoOptions options;
    options.sphere = synth::Sphere{{0.8, -0.5, 10}, 0.25};  // about 6 % of the width, off-axis
    options.sphereSamples = 2;
    const synth::CoefficientMaterial nothingMaterial(model::ReflectanceModel::Cubic, {});
    s->photo = synth::renderSyntheticPhoto(model::Mesh{}, nothingMaterial, s->camera,
                                           Eigen::Vector3d(0.2, 0.3, -0.93).normalized(), options);
    s->outlines = calib::detectSpheres(s->photo);
    return s;
}

// ---- What the rows share ------------------------------------------------------------------

// What the rows' bodies work on; it outlives the runs. As in a running session, the moments and
// the fit results keep their storage between refits.
struct SpeedContext {
    std::unique_ptr<SpeedWorkload> w;
    int side = 0;                         // the grid's, in vertices
    int photoWidth = 0, photoHeight = 0;  // the workload's photo
    int threads = 0;
    model::ReflectanceModel polynomial = model::ReflectanceModel::CosCubic;  // the moments' model
    samples::Moments moments;  // add_photo_refit keeps adding the extra photo to them
    fit::FitResult fitted;     // the CPU bodies' fit
    fit::FitResult gpuFitted;  // the GPU bodies'
    pipeline::GpuStages* gpu = nullptr;  // the engine's GPU stages (the Session's); null: no GPU twins in this run
    fit::GpuFitOptions gpuFitOptions;
    samples::GpuMomentsOptions gpuMomentOptions;  // the GPU normal equations' too
    // The parts of the names: "<vertices>v", "<photos>photos", "<megapixels>MP".
    std::string vertices, photos, megapixels;

    Job job() const { return Job({}, nullptr, threads); }
};

// ---- The rows -----------------------------------------------------------------------------

using SpeedBody = std::function<void(benchmark::State&)>;

// A stage's CPU/GPU comparison under "gpu": <key>_cpu_seconds, <key>_gpu_seconds, <key>_speedup,
// and a line of the printed comparison (kSummaryOrder) unless the label is empty.
struct GpuFigure {
    std::string key;
    std::string label;
};

// One stage: its CPU body and its GPU twin (none where the stage has no GPU body or the run no
// GPU). The twins are named <name>/cpu and <name>/gpu. What the two bodies share is made when the
// row is, and captured by both.
struct SpeedRow {
    std::string name;
    SpeedBody cpu;
    SpeedBody gpu;
    int iterations = 1;
    bool plainCpuName = false;   // the CPU twin is named <name> alone (the names older than the twins)
    bool batchWithNext = false;  // one batch with the next row: a batch's CPU twins run before its GPU twins
    std::optional<GpuFigure> figure;
};

// full_refit: the moments rebuilt from the sample store, then the per-vertex fit.
SpeedRow fullRefitRow(SpeedContext& c) {
    auto rebuilt = std::make_shared<samples::Moments>(c.moments);
    SpeedRow row{.name = "full_refit/" + c.vertices + "/" + c.photos,
                 .cpu = [&c, rebuilt](benchmark::State& st) {
                     for (auto _ : st) {
                         rebuilt->rebuild(c.polynomial, c.w->mesh, c.w->store, c.threads);
                         fit::fitVertices(*rebuilt, {}, c.job(), c.fitted);
                         benchmark::DoNotOptimize(c.fitted.coefficients.data());
                     }
                 },
                 .iterations = 3,
                 .plainCpuName = true,
                 .batchWithNext = true,  // its GPU twin runs after fit_from_moments' CPU twin
                 .figure = GpuFigure{"full_refit", "full refit (moments + fit)"}};
    if (c.gpu) {
        auto gpuRebuilt = std::make_shared<samples::Moments>();
        row.gpu = [&c, gpuRebuilt](benchmark::State& st) {
            for (auto _ : st) {
                if (auto r = c.gpu->moments.build(c.polynomial, c.w->mesh, c.w->store, *gpuRebuilt, c.gpuMomentOptions); !r)
                    st.SkipWithError(r.error().message.c_str());
                if (auto r = c.gpu->fitter.fit(*gpuRebuilt, {}, c.gpuFitted, c.gpuFitOptions); !r)
                    st.SkipWithError(r.error().message.c_str());
                benchmark::DoNotOptimize(c.gpuFitted.coefficients.data());
            }
        };
    }
    return row;
}

// fit_from_moments: the per-vertex fit alone, the session's moments given.
SpeedRow fitFromMomentsRow(SpeedContext& c) {
    SpeedRow row{.name = "fit_from_moments/" + c.vertices,
                 .cpu = [&c](benchmark::State& st) {
                     for (auto _ : st) {
                         fit::fitVertices(c.moments, {}, c.job(), c.fitted);
                         benchmark::DoNotOptimize(c.fitted.coefficients.data());
                     }
                 },
                 .iterations = 3,
                 .figure = GpuFigure{"fit", "fit from moments"}};
    if (c.gpu)
        row.gpu = [&c](benchmark::State& st) {
            for (auto _ : st) {
                if (auto r = c.gpu->fitter.fit(c.moments, {}, c.gpuFitted, c.gpuFitOptions); !r)
                    st.SkipWithError(r.error().message.c_str());
                benchmark::DoNotOptimize(c.gpuFitted.coefficients.data());
            }
        };
    return row;
}

// One next-light suggestion for the workload's view: votes, 10 simulated shadow maps; scored on
// the GPU when asked.
SpeedBody suggestBody(SpeedContext& c, const suggest::SuggestOptions& options, bool onGpu) {
    return [&c, options, onGpu](benchmark::State& st) {
        suggest::GpuScorer* scorer = onGpu ? &c.gpu->scorer : nullptr;
        for (auto _ : st) {
            auto r = suggest::suggestLights(c.w->mesh, c.w->store, c.w->camera, options, std::nullopt, c.job(), scorer);
            if (!r) st.SkipWithError(r.error().message.c_str());
            else benchmark::DoNotOptimize(r->ranked.data());
        }
    };
}

// suggest: the light measure, whose scoring has a GPU twin.
SpeedRow suggestRow(SpeedContext& c) {
    SpeedRow row{.name = "suggest/" + c.vertices + "/" + c.photos,
                 .cpu = suggestBody(c, {}, false),
                 .iterations = 2,
                 .figure = GpuFigure{"suggest", "one suggestion (scoring on the GPU)"}};
    if (c.gpu) row.gpu = suggestBody(c, {}, true);
    return row;
}

// suggest_<measure>: a measure scored on the CPU alone: the default coverage measure (the spread
// candidates ranked without shadows first, the best 10 simulated) or METHOD's θ measure (suggest
// --measure reflection).
SpeedRow cpuSuggestRow(SpeedContext& c, const std::string& stage, suggest::SuggestMeasure measure) {
    suggest::SuggestOptions options;
    options.measure = measure;
    return {.name = stage + "/" + c.vertices + "/" + c.photos, .cpu = suggestBody(c, options, false), .iterations = 2};
}

// add_photo_refit: the session's ingest, a photo's samples added to the moments, then the fit. On
// the GPU the moments go up and come back (samples/gpu_moments.h), then the fit there.
SpeedRow addPhotoRow(SpeedContext& c) {
    SpeedRow row{.name = "add_photo_refit/" + c.vertices,
                 .cpu = [&c](benchmark::State& st) {
                     for (auto _ : st) {
                         c.moments.add(c.w->mesh, c.w->extraPhoto, c.threads);
                         fit::fitVertices(c.moments, {}, c.job(), c.fitted);
                         benchmark::DoNotOptimize(c.fitted.coefficients.data());
                     }
                 },
                 .iterations = 5,
                 .plainCpuName = true,
                 .figure = GpuFigure{"add_photo_refit", "add a photo and refit"}};
    if (c.gpu) {
        auto added = std::make_shared<samples::Moments>(c.moments);  // copied before the CPU twin adds to them
        row.gpu = [&c, added](benchmark::State& st) {
            for (auto _ : st) {
                if (auto r = c.gpu->moments.add(c.w->mesh, c.w->extraPhoto, +1.0, *added, c.gpuMomentOptions); !r)
                    st.SkipWithError(r.error().message.c_str());
                if (auto r = c.gpu->fitter.fit(*added, {}, c.gpuFitted, c.gpuFitOptions); !r)
                    st.SkipWithError(r.error().message.c_str());
                benchmark::DoNotOptimize(c.gpuFitted.coefficients.data());
            }
        };
    }
    return row;
}

// hsh2's add_photo_refit on the GPU: GpuNormalEquations::add, then the GPU's basis fit.
SpeedBody gpuBasisAddPhotoBody(SpeedContext& c) {
    return [&c](benchmark::State& st) {
        const samples::SampleStore first = firstPhotos(*c.w);
        samples::NormalEquations eq;
        eq.rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, c.w->mesh, first, c.threads);
        fit::FitResult r;
        for (auto _ : st) {
            if (auto e = c.gpu->equations.add(c.w->mesh, c.w->extraPhoto, +1.0, eq, c.gpuMomentOptions); !e)
                st.SkipWithError(e.error().message.c_str());
            if (auto f = c.gpu->basisFitter.fit(eq, {}, r, c.gpuFitOptions); !f) st.SkipWithError(f.error().message.c_str());
            benchmark::DoNotOptimize(r.coefficients.data());
        }
    };
}

// add_photo_refit/<model>: every other model (general normal equations, fit/basis_fitter.h): one
// photo added to equations that already hold 20 photos, then the refit of every vertex. One
// batch: hsh2's GPU twin runs after the last model's CPU twin.
std::vector<SpeedRow> basisAddPhotoRows(SpeedContext& c) {
    std::vector<SpeedRow> rows;
    for (const auto m : model::allModels()) {
        if (model::isPolynomial(m)) continue;  // the moments' add_photo_refit
        SpeedRow row{.name = "add_photo_refit/" + std::string(model::modelName(m)) + "/" + c.vertices,
                     .cpu = [&c, m](benchmark::State& st) {
                         const samples::SampleStore first = firstPhotos(*c.w);
                         samples::NormalEquations eq;
                         eq.rebuild(m, model::FitDomain::Srgb, c.w->mesh, first, c.threads);
                         fit::FitResult r;
                         for (auto _ : st) {
                             eq.add(c.w->mesh, c.w->extraPhoto, c.threads);
                             fit::fitVertices(eq, {}, c.job(), r);
                             benchmark::DoNotOptimize(r.coefficients.data());
                         }
                         st.counters["bytes_per_vertex"] = static_cast<double>(eq.memoryBytes()) / c.w->mesh.vertexCount();
                     },
                     .iterations = 3,
                     .plainCpuName = true,
                     .batchWithNext = true};
        if (m == model::ReflectanceModel::Hsh2) {
            row.figure = GpuFigure{"basis_add_photo_refit", "add a photo to hsh2 and refit"};
            if (c.gpu) row.gpu = gpuBasisAddPhotoBody(c);
        }
        rows.push_back(std::move(row));
    }
    if (!rows.empty()) rows.back().batchWithNext = false;
    return rows;
}

// learn_basis: learning the learned model's basis (samples/basis_learning.h) from the first 20
// photos, the fixed cost that model adds to a rebuild of its normal equations.
SpeedRow learnBasisRow(SpeedContext& c) {
    return {.name = "learn_basis/" + c.vertices,
            .cpu = [&c](benchmark::State& st) {
                const samples::SampleStore first = firstPhotos(*c.w);
                for (auto _ : st) {
                    const auto basis = samples::learnBasis(c.w->mesh, first, model::FitDomain::Srgb, {}, c.threads);
                    benchmark::DoNotOptimize(basis.values.data());
                }
            },
            .iterations = 3,
            .plainCpuName = true};
}

// fit_basis/hsh2: the per-vertex fit of the largest basis model (hsh2, 27 floats) from its normal
// equations (20 photos), which both twins share.
SpeedRow basisFitRow(SpeedContext& c) {
    auto equations = std::make_shared<samples::NormalEquations>();
    equations->rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, c.w->mesh, firstPhotos(*c.w), c.threads);
    SpeedRow row{.name = "fit_basis/hsh2/" + c.vertices,
                 .cpu = [&c, equations](benchmark::State& st) {
                     fit::FitResult r;
                     for (auto _ : st) {
                         fit::fitVertices(*equations, {}, c.job(), r);
                         benchmark::DoNotOptimize(r.coefficients.data());
                     }
                 },
                 .iterations = 3,
                 .figure = GpuFigure{"basis_fit", "fit hsh2 from its normal equations"}};
    if (c.gpu)
        row.gpu = [&c, equations](benchmark::State& st) {
            fit::FitResult r;
            for (auto _ : st) {
                if (auto f = c.gpu->basisFitter.fit(*equations, {}, r, c.gpuFitOptions); !f)
                    st.SkipWithError(f.error().message.c_str());
                benchmark::DoNotOptimize(r.coefficients.data());
            }
        };
    return row;
}

// rebuild_basis/hsh2: the rebuild of hsh2's normal equations from 20 photos (a change of model, a
// reopened project).
SpeedRow basisRebuildRow(SpeedContext& c) {
    SpeedRow row{.name = "rebuild_basis/hsh2/" + c.vertices,
                 .cpu = [&c](benchmark::State& st) {
                     const samples::SampleStore first = firstPhotos(*c.w);
                     samples::NormalEquations eq;
                     for (auto _ : st) {
                         eq.rebuild(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, c.w->mesh, first, c.threads);
                         benchmark::DoNotOptimize(eq.row(0));
                     }
                 },
                 .iterations = 3,
                 .figure = GpuFigure{"basis_rebuild", ""}};  // in the JSON only
    if (c.gpu)
        row.gpu = [&c](benchmark::State& st) {
            const samples::SampleStore first = firstPhotos(*c.w);
            samples::NormalEquations eq;
            for (auto _ : st) {
                if (auto e = c.gpu->equations.build(model::ReflectanceModel::Hsh2, model::FitDomain::Srgb, c.w->mesh,
                                                    first, eq, c.gpuMomentOptions);
                    !e)
                    st.SkipWithError(e.error().message.c_str());
                benchmark::DoNotOptimize(eq.row(0));
            }
        };
    return row;
}

// propagate_refit: on the folded workload, the pass that lends the folds samples and the refit
// with the borrowed samples in.
SpeedRow propagateRow(SpeedContext& c) {
    auto folded = foldedStore(*c.w, c.side);
    return {.name = "propagate_refit/" + c.vertices + "/" + c.photos,
            .cpu = [&c, folded](benchmark::State& st) {
                const auto rings = model::vertexRings(c.w->mesh);
                const std::vector<bool> seen(c.w->mesh.vertexCount(), true);
                const std::vector<const std::vector<bool>*> sees(folded->photos().size(), &seen);
                auto m = samples::Moments::build(c.polynomial, c.w->mesh, *folded, c.threads);
                for (auto _ : st) {
                    const auto pr = samples::propagateSamples(c.w->mesh, rings, *folded, sees, {}, 0.05f, c.job());
                    m.addBorrowed(c.w->mesh, *folded, pr, +1.0, c.threads);
                    fit::fitVertices(m, {}, c.job(), c.fitted);
                    m.addBorrowed(c.w->mesh, *folded, pr, -1.0, c.threads);
                    st.counters["receivers"] = static_cast<double>(pr.receivers);
                    st.counters["borrowed"] = static_cast<double>(pr.samples);
                    st.counters["passes"] = pr.iterations;
                }
            },
            .iterations = 2,
            .plainCpuName = true};
}

// project_photo: the workload's photo projected onto the mesh. On the GPU the photo and the mesh
// upload count: a new photo arrives each time.
SpeedRow projectRow(SpeedContext& c) {
    SpeedRow row{.name = "project_photo/" + c.vertices + "/" + c.megapixels,
                 .cpu = [&c](benchmark::State& st) {
                     samples::ProjectionOptions o;
                     for (auto _ : st) {
                         auto s = samples::projectPhoto(c.w->mesh, c.w->camera, c.w->light, c.w->photo, 1, o, c.job());
                         benchmark::DoNotOptimize(s->keptCount());
                     }
                 },
                 .iterations = 3,
                 .figure = GpuFigure{"project", "project a photo"}};
    if (c.gpu)
        row.gpu = [&c](benchmark::State& st) {
            samples::ProjectionOptions o;
            for (auto _ : st) {
                auto s = c.gpu->projector.project(c.w->mesh, c.w->camera, c.w->light, c.w->photo, 1, o);
                if (!s) st.SkipWithError(s.error().message.c_str());
                else benchmark::DoNotOptimize(s->keptCount());
            }
        };
    return row;
}

// render_relit: the fitted model relit from the workload's camera (its photo size), shadow map
// included.
SpeedRow renderRow(SpeedContext& c) {
    SpeedRow row{.name = "render_relit/" + c.vertices + "/" + c.megapixels,
                 .cpu = [&c](benchmark::State& st) {
                     for (auto _ : st) {
                         auto r = render::renderRelit(c.w->mesh, c.fitted, c.w->camera, c.w->light, {}, c.job());
                         benchmark::DoNotOptimize(r.rgba.data);
                     }
                 },
                 .iterations = 2,
                 .figure = GpuFigure{"render", "relight a frame"}};
    if (c.gpu)
        row.gpu = [&c](benchmark::State& st) {
            for (auto _ : st) {
                auto r = c.gpu->renderer.render(c.w->mesh, c.fitted, c.w->camera, c.w->light);
                if (!r) st.SkipWithError(r.error().message.c_str());
                else benchmark::DoNotOptimize(r->rgba.data);
            }
        };
    return row;
}

// The chrome sphere: sphere_outline on a whole photo, then highlight_and_direction per photo (when
// the outline was found), on the CPU.
void appendSphereRows(const SpeedContext& c, std::vector<SpeedRow>& rows) {
    auto sphere = makeSphereScene(c.photoWidth, c.photoHeight);
    rows.push_back({.name = "sphere_outline/" + c.megapixels,
                    .cpu = [sphere](benchmark::State& st) {
                        for (auto _ : st) benchmark::DoNotOptimize(calib::detectSpheres(sphere->photo));
                    },
                    .iterations = 3,
                    .plainCpuName = true});
    if (sphere->outlines)
        rows.push_back({.name = "highlight_and_direction/" + c.megapixels,
                        .cpu = [sphere](benchmark::State& st) {
                            for (auto _ : st) {
                                const auto h = calib::detectHighlight(sphere->photo, sphere->outlines->front());
                                benchmark::DoNotOptimize(
                                    calib::lightFromHighlight(h.pixel, sphere->outlines->front(), sphere->camera));
                            }
                        },
                        .iterations = 20,
                        .plainCpuName = true});
}

// The table: every stage's row, in the order they run (the printed runs' order and the JSON's).
std::vector<SpeedRow> speedRows(SpeedContext& c) {
    std::vector<SpeedRow> rows;
    rows.push_back(fullRefitRow(c));
    rows.push_back(fitFromMomentsRow(c));
    rows.push_back(suggestRow(c));
    rows.push_back(cpuSuggestRow(c, "suggest_coverage", suggest::SuggestMeasure::Coverage));
    rows.push_back(cpuSuggestRow(c, "suggest_reflection", suggest::SuggestMeasure::Reflection));
    rows.push_back(addPhotoRow(c));
    std::ranges::move(basisAddPhotoRows(c), std::back_inserter(rows));
    rows.push_back(learnBasisRow(c));
    rows.push_back(basisFitRow(c));
    rows.push_back(basisRebuildRow(c));
    rows.push_back(propagateRow(c));
    rows.push_back(projectRow(c));
    rows.push_back(renderRow(c));
    appendSphereRows(c, rows);
    return rows;
}

// ---- The driver ---------------------------------------------------------------------------

void registerTwin(const std::string& name, const SpeedBody& body, int iterations) {
    benchmark::RegisterBenchmark(name.c_str(), body)->Unit(benchmark::kMillisecond)->Iterations(iterations);
}

void registerBatch(std::span<const SpeedRow> batch) {
    for (const auto& row : batch) registerTwin(row.plainCpuName ? row.name : row.name + "/cpu", row.cpu, row.iterations);
    for (const auto& row : batch)
        if (row.gpu) registerTwin(row.name + "/gpu", row.gpu, row.iterations);
}

// Registers the rows, runs them (printed as they run unless told not to) and returns the runs.
json runRows(std::span<const SpeedRow> rows, bool print) {
    std::size_t batchStart = 0;
    for (std::size_t i = 0; i < rows.size(); ++i) {
        if (rows[i].batchWithNext && i + 1 < rows.size()) continue;
        registerBatch(rows.subspan(batchStart, i + 1 - batchStart));
        batchStart = i + 1;
    }
    RecordingReporter reporter(print);
    benchmark::RunSpecifiedBenchmarks(&reporter);
    benchmark::ClearRegisteredBenchmarks();
    return reporter.records;
}

// The printed comparison's lines, in their order (basis_rebuild is in the JSON only).
constexpr std::array<std::string_view, 8> kSummaryOrder = {
    "fit", "full_refit", "add_photo_refit", "basis_add_photo_refit", "project", "render", "basis_fit", "suggest"};

struct MeasuredFigure {
    const GpuFigure* figure;
    double cpuSeconds, gpuSeconds;
};

// A twin's seconds among the runs (Google Benchmark appends "/iterations:N" to the names); 0
// when it did not run.
double twinSeconds(const json& runs, const std::string& stage, bool gpuRun) {
    for (const auto& r : runs) {
        const std::string name = r["name"];
        if (name.starts_with(stage) && (name.find("/gpu") != std::string::npos) == gpuRun)
            return r["seconds"].get<double>();
    }
    return 0.0;
}

std::vector<MeasuredFigure> measureFigures(std::span<const SpeedRow> rows, const json& runs) {
    std::vector<MeasuredFigure> figures;
    for (const auto& row : rows)
        if (row.figure)
            figures.push_back({&*row.figure, twinSeconds(runs, row.name, false), twinSeconds(runs, row.name, true)});
    return figures;
}

json figuresJson(std::span<const MeasuredFigure> figures, const std::string& device) {
    json gpu = {{"device", device}};
    for (const auto& f : figures) {
        gpu[f.figure->key + "_cpu_seconds"] = f.cpuSeconds;
        gpu[f.figure->key + "_gpu_seconds"] = f.gpuSeconds;
        gpu[f.figure->key + "_speedup"] = f.gpuSeconds > 0 ? f.cpuSeconds / f.gpuSeconds : 0.0;
    }
    return gpu;
}

void printFigures(std::span<const MeasuredFigure> figures, const std::string& device) {
    std::cout << std::fixed << std::setprecision(2) << "on " << device << ":\n";
    for (const std::string_view key : kSummaryOrder)
        for (const auto& f : figures)
            if (f.figure->key == key)
                std::cout << "  " << f.figure->label << ": CPU " << f.cpuSeconds * 1e3 << " ms, GPU "
                          << f.gpuSeconds * 1e3 << " ms, GPU " << f.cpuSeconds / f.gpuSeconds << "× the CPU's speed\n";
}

// The sample store's memory, split into its per-sample and per-vertex parts; printed when asked.
json storeMemory(const SpeedWorkload& w, int photos, bool print) {
    const double samplesKept = static_cast<double>(w.store.keptCount());
    const double perSample = sizeof(samples::Rgb16);
    const double perVertex = (static_cast<double>(w.store.memoryBytes()) - samplesKept * perSample) /
                             static_cast<double>(w.mesh.vertexCount());
    json memory = {{"samples", w.store.keptCount()},
                   {"store_bytes", w.store.memoryBytes()},
                   {"bytes_per_sample", perSample},
                   {"store_bytes_per_vertex", perVertex},
                   {"moment_bytes_per_vertex", sizeof(samples::VertexMoments) + sizeof(std::uint32_t)}};
    if (print)
        std::cout << std::fixed << std::setprecision(2) << "sample store: " << w.store.memoryBytes() / 1e6
                  << " MB for " << w.store.keptCount() << " samples = " << perSample << " B/sample + "
                  << perVertex << " B/vertex (bit index for " << photos << " photos); moments "
                  << memory["moment_bytes_per_vertex"].get<std::size_t>() << " B/vertex\n";
    return memory;
}

}  // namespace

json runSpeedBench(const SpeedBenchArgs& a, const GlobalOptions& g) {
    const int side = a.quick ? 317 : 1000;
    const int photos = a.quick ? 20 : 114;
    const int pw = a.quick ? 2000 : 6000, ph = a.quick ? 1500 : 4000;
    std::cerr << "preparing the speed workload: " << side * side << " vertices, " << photos
              << " photos with every sample kept, a " << pw << "×" << ph << " photo…" << std::endl;
    SpeedContext c;
    c.w = makeSpeedWorkload(side, photos, pw, ph);
    c.side = side;
    c.photoWidth = pw;
    c.photoHeight = ph;
    c.threads = Job({}, nullptr, g.threads).threads();
    c.moments = samples::Moments::build(c.polynomial, c.w->mesh, c.w->store, c.threads);
    c.fitted = fit::fitVertices(c.moments, {}, c.job());
    c.vertices = std::to_string(c.w->mesh.vertexCount()) + "v";
    c.photos = std::to_string(photos) + "photos";
    c.megapixels = std::to_string(pw * ph / 1000000) + "MP";
    c.gpuFitOptions.memoryBudget = g.gpuMemoryBudgetMiB << 20;
    c.gpuMomentOptions.memoryBudget = c.gpuFitOptions.memoryBudget;
    // The stages on the CPU and, with a GPU device, on the GPU: the same workload in one run.
    auto device = openDevice(g);
    std::optional<pipeline::GpuStages> stages;
    if (device && device->context) {
        if (auto made = pipeline::GpuStages::create(*device->context)) stages.emplace(std::move(*made));
        else std::cerr << "relume: warning: the GPU is not benchmarked: " << made.error().message << std::endl;
    }
    if (stages) c.gpu = &*stages;

    const std::vector<SpeedRow> rows = speedRows(c);
    const json runs = runRows(rows, !a.json);
    const json memory = storeMemory(*c.w, photos, !a.json);
    json gpu = nullptr;
    if (c.gpu) {
        const auto figures = measureFigures(rows, runs);
        gpu = figuresJson(figures, device->description);
        if (!a.json) printFigures(figures, device->description);
    } else if (!a.json) {
        std::cout << "no GPU in this run (" << (device ? device->notice : device.error().message)
                  << "); `relume bench --only gpu` measures the GPU engine's figures\n";
    }
    return {{"runs", runs}, {"memory", memory}, {"threads", c.threads}, {"gpu", gpu}};
}

}  // namespace relume::cli
