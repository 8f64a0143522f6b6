#include "pipeline/model_selection.h"

#include <algorithm>
#include <cmath>
#include <mutex>

#include "base/parallel.h"
#include "fit/basis_fitter.h"
#include "model/color.h"
#include "raster/views.h"
#include "samples/basis_learning.h"
#include "samples/moments.h"
#include "samples/normal_equations.h"

namespace relume::pipeline {

namespace {

constexpr float kMinCosLight = 0.05f;  // samples::ProjectionOptions::minCosLight

// One sample of a scored vertex: its photo's fold, what the basis reads, the stored colour.
struct HeldSample {
    int fold, photo;
    model::BasisInput in;
    samples::Rgb16 rgb;
    bool unoccluded;  // no cast shadow (the photo's shadow map)
    int exponent;     // the photo's range exponent (samples::PhotoSamples::rangeExponent)
};

// The scored vertices' samples, gathered once from the store, photo by photo (one shadow map
// at a time).
std::vector<std::vector<HeldSample>> gatherSamples(const Session& s, const std::vector<std::uint32_t>& vertices,
                                                   int folds, const Job& job) {
    const auto& photos = s.store().photos();
    const auto& mesh = s.mesh();
    std::vector<std::vector<HeldSample>> out(vertices.size());
    for (std::size_t p = 0; p < photos.size(); ++p) {
        job.checkCancelled();
        const auto& photo = photos[p];
        const raster::ShadowMap shadow(mesh, photo.light(), s.project().settings.depthMapSize, job.threads());
        parallelRanges(vertices.size(), job.threads(), [&](std::size_t b, std::size_t e) {
            for (std::size_t i = b; i < e; ++i) {
                const std::uint32_t v = vertices[i];
                if (!photo.has(v)) continue;
                out[i].push_back({static_cast<int>(p % folds), static_cast<int>(p),
                                  samples::basisInput(mesh, v, photo.cameraCenter(), photo.light()),
                                  photo.rgb()[photo.indexOf(v)], shadow.unoccluded(mesh.positions[v], mesh.normals[v]),
                                  photo.rangeExponent()});
            }
        });
    }
    return out;
}

// Squared errors and value counts per photo.
struct PhotoErrors {
    std::vector<double> squared;
    std::vector<std::size_t> values;
    explicit PhotoErrors(std::size_t photos) : squared(photos, 0.0), values(photos, 0) {}
};

// k-fold errors of one candidate on one vertex's samples, added to `e`. `foldBases`: for the
// learned model, the basis learned without each fold's photos (empty for the other models).
void vertexError(model::ReflectanceModel m, model::FitDomain d, const std::vector<HeldSample>& samples,
                 int folds, const fit::FitOptions& fo, const std::vector<model::LearnedBasis>& foldBases,
                 PhotoErrors& e) {
    const auto& info = model::modelInfo(m);
    const int k = info.terms;
    // The polynomial models are fitted on lit samples only and render 0 in attached or cast shadow
    // (ambient 0), as the projection and the renderer treat them.
    auto trains = [&](const HeldSample& h) { return info.fitsShadows || (h.in.nl > kMinCosLight && h.unoccluded); };
    const std::size_t size = samples::rowSize(k);
    std::vector<double> all(size, 0.0), row(size);
    std::vector<float> phi(samples.size() * k);
    std::vector<std::array<double, 3>> y(samples.size());
    std::vector<std::uint32_t> foldCount(folds, 0);
    std::uint32_t used = 0;
    auto evaluate = [&](const model::LearnedBasis* basis) {
        for (std::size_t i = 0; i < samples.size(); ++i) model::evaluateBasis(m, samples[i].in, &phi[i * k], false, basis);
    };
    const bool perFold = info.learnedBasis;
    if (!perFold) evaluate(nullptr);
    for (std::size_t i = 0; i < samples.size(); ++i) {
        samples::sampleInDomain(samples[i].rgb, d, y[i].data(), samples[i].exponent);
        if (!trains(samples[i])) continue;
        if (!perFold) samples::addSampleToRow(all.data(), k, &phi[i * k], y[i].data(), +1.0);
        ++foldCount[samples[i].fold];
        ++used;
    }
    for (int f = 0; f < folds; ++f) {
        if (perFold) {
            // A basis per fold: the rows are summed afresh from the other folds' samples.
            evaluate(&foldBases[f]);
            std::fill(row.begin(), row.end(), 0.0);
            for (std::size_t i = 0; i < samples.size(); ++i)
                if (samples[i].fold != f && trains(samples[i]))
                    samples::addSampleToRow(row.data(), k, &phi[i * k], y[i].data(), +1.0);
        } else {
            row = all;
            for (std::size_t i = 0; i < samples.size(); ++i)
                if (samples[i].fold == f && trains(samples[i]))
                    samples::addSampleToRow(row.data(), k, &phi[i * k], y[i].data(), -1.0);
        }
        const auto fit = fit::fitBasisRow(m, row.data(), used - foldCount[f], fo);
        for (std::size_t i = 0; i < samples.size(); ++i) {
            if (samples[i].fold != f) continue;
            // Without a fit the vertex renders as unobserved: scored as black, like a shadow.
            std::array<float, 3> predicted{};
            if (fit.degree >= 0 && (info.fitsShadows || (samples[i].in.nl > 0 && samples[i].unoccluded)))
                predicted = model::combine(m, fit.coefficients, &phi[i * k]);
            double measured[3];
            samples::sampleInDomain(samples[i].rgb, model::FitDomain::Srgb, measured, samples[i].exponent);
            for (int c = 0; c < 3; ++c) {
                float p = std::clamp(predicted[c], 0.0f, 1.0f);
                if (d == model::FitDomain::Linear) p = model::linearToSrgb(p);
                // As shown: a colour correction's values above 1 are white, as the prediction is.
                const double shown = std::min(measured[c], 1.0);
                e.squared[samples[i].photo] += (p - shown) * (p - shown);
                ++e.values[samples[i].photo];
            }
        }
    }
}

// The learned model's basis without each fold's photos, learned from the scored vertices'
// samples in `domain`: a held-out photo never shapes the basis that predicts it.
std::vector<model::LearnedBasis> foldBases(model::ReflectanceModel m, model::FitDomain domain,
                                           const std::vector<std::vector<HeldSample>>& held, int folds,
                                           const Job& job) {
    std::vector<model::LearnedBasis> bases;
    samples::BasisLearningOptions options;
    options.terms = model::modelInfo(m).terms;
    for (int f = 0; f < folds; ++f) {
        job.checkCancelled();
        std::vector<std::vector<samples::LightSample>> teaching(held.size());
        double y[3];
        for (std::size_t v = 0; v < held.size(); ++v)
            for (const HeldSample& h : held[v]) {
                if (h.fold == f) continue;
                samples::sampleInDomain(h.rgb, domain, y, h.exponent);
                teaching[v].push_back({h.in.u, h.in.v, h.in.w,
                                       {static_cast<float>(y[0]), static_cast<float>(y[1]), static_cast<float>(y[2])}});
            }
        bases.push_back(samples::learnBasis(teaching, options, job.threads()));
    }
    return bases;
}

}  // namespace

Expected<model::ModelSelection> scoreModels(Session& s, const ModelSelectionOptions& o, const Job& job) {
    if (o.folds < 2) return fail("model selection needs at least 2 folds");
    std::size_t fitPhotos = 0;
    for (const auto& p : s.project().photos) fitPhotos += p.role == model::PhotoRole::Fit && model::hasUsableLight(p);
    if (fitPhotos < static_cast<std::size_t>(2 * o.folds))
        return fail("choosing the model needs at least " + std::to_string(2 * o.folds) + " fit photos with lights (" +
                    std::to_string(fitPhotos) + " now; fewer folds need fewer); choose a model by name until then");
    // Every candidate is scored on every sample the cameras see, shadowed or not (what the
    // shadow-fitting models keep): the project's model is switched to one of those while scoring.
    const model::Settings before = s.project().settings;
    if (!model::modelInfo(before.model).fitsShadows)
        s.scoreWithModel(model::ReflectanceModel::Hsh2);
    // The project's model as before on every way out, errors and cancellation included.
    struct RestoreModel {
        Session& session;
        ~RestoreModel() { session.restoreModel(); }
    } restoreModel{s};
    auto summary = s.updateSamples(job);
    if (!summary) return std::unexpected(summary.error());
    const std::size_t photos = s.store().photos().size();
    if (photos < static_cast<std::size_t>(2 * o.folds))
        return fail("choosing the model needs at least " + std::to_string(2 * o.folds) + " fit photos with samples (" +
                    std::to_string(photos) + " now); choose a model by name until then");
    auto candidates = o.candidates;
    if (candidates.empty())
        for (auto m : model::allModels())
            for (auto d : {model::FitDomain::Linear, model::FitDomain::Srgb}) candidates.push_back({m, d});
    std::erase_if(candidates, [&](const auto& c) { return model::modelInfo(c.first).floats() > o.maxFloats; });
    if (candidates.empty()) return fail("no candidate model fits in " + std::to_string(o.maxFloats) + " floats a vertex");

    // An even subset of the vertices that have samples.
    std::vector<std::uint32_t> observed;
    const auto& store = s.store();
    for (std::uint32_t v = 0; v < s.mesh().vertexCount(); ++v)
        for (const auto& p : store.photos())
            if (p.has(v)) {
                observed.push_back(v);
                break;
            }
    std::vector<std::uint32_t> vertices;
    const std::size_t stride = std::max<std::size_t>(1, (observed.size() + o.maxVertices - 1) / std::max<std::size_t>(1, o.maxVertices));
    for (std::size_t i = 0; i < observed.size(); i += stride) vertices.push_back(observed[i]);
    if (vertices.empty()) return fail("no vertex has samples yet; nothing to choose a model from");
    job.report(0.0, "choosing the model");
    const auto held = gatherSamples(s, vertices, o.folds, job);

    model::ModelSelection selection;
    selection.folds = o.folds;
    for (std::size_t c = 0; c < candidates.size(); ++c) {
        job.checkCancelled();
        job.report(static_cast<double>(c) / candidates.size(), "choosing the model");
        const auto bases = model::modelInfo(candidates[c].first).learnedBasis
                               ? foldBases(candidates[c].first, candidates[c].second, held, o.folds, job)
                               : std::vector<model::LearnedBasis>{};
        std::mutex mutex;
        PhotoErrors total(photos);
        parallelRanges(held.size(), job.threads(), [&](std::size_t b, std::size_t e) {
            PhotoErrors local(photos);
            for (std::size_t i = b; i < e; ++i)
                vertexError(candidates[c].first, candidates[c].second, held[i], o.folds, o.fit, bases, local);
            std::lock_guard lock(mutex);
            for (std::size_t p = 0; p < photos; ++p) {
                total.squared[p] += local.squared[p];
                total.values[p] += local.values[p];
            }
        });
        // The mean over the held-out photos of each photo's PSNR, as validation reports it.
        double psnr = 0;
        std::size_t scored = 0, values = 0;
        for (std::size_t p = 0; p < photos; ++p) {
            if (!total.values[p]) continue;
            psnr += 10.0 * std::log10(1.0 / std::max(total.squared[p] / total.values[p], 1e-12));
            ++scored;
            values += total.values[p];
        }
        selection.samples = values / 3;
        selection.scores.push_back({candidates[c].first, candidates[c].second, scored ? psnr / scored : 0.0});
    }
    std::stable_sort(selection.scores.begin(), selection.scores.end(),
                     [](const auto& a, const auto& b) { return a.heldOutPsnrSrgb > b.heldOutPsnrSrgb; });
    job.report(1.0, "choosing the model");
    return selection;
}

Expected<model::ModelSelection> selectModel(Session& s, const ModelSelectionOptions& o, const Job& job) {
    auto selection = scoreModels(s, o, job);
    if (!selection) return std::unexpected(selection.error());
    const auto& best = selection->scores.front();
    if (auto st = s.setModel(best.model, best.domain, *selection); !st) return std::unexpected(st.error());
    return selection;
}

}  // namespace relume::pipeline
