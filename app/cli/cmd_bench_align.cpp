// `relume bench --only align`: the alignment figures of docs/method.md "Alignment", measured. Each photo's
// reference camera is perturbed at random and refined by mutual information; the mean
// reprojection distance of the mesh's vertices to the reference is reported per start.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "cmd_bench_align.h"
#include "lab/align_experiments.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json experimentJson(const lab::AlignExperiment& e, const std::string& device) {
    json trials = json::array(), photos = json::array();
    for (const auto& t : e.trials)
        trials.push_back({{"photo", t.photo},
                          {"start", t.start},
                          {"start_px", t.startPx},
                          {"final_px", t.finalPx},
                          {"converged", t.converged},
                          {"mi_before", t.miBefore},
                          {"mi_after", t.miAfter},
                          {"evaluations", t.evaluations},
                          {"seconds", t.seconds}});
    for (const auto& p : e.photos)
        photos.push_back({{"photo", p.photo},
                          {"trials", p.trials},
                          {"within_threshold", p.within},
                          {"median_px", p.medianPx},
                          {"p90_px", p.p90Px},
                          {"max_px", p.maxPx},
                          {"mean_seconds", p.meanSeconds}});
    return {{"name", e.name}, {"region", align::miRegionName(e.region)}, {"device", device}, {"threshold_px", e.thresholdPx},
            {"photos", photos}, {"trials", trials}};
}

void printSummary(const lab::AlignExperiment& e) {
    std::cout << e.name << " (MI region " << align::miRegionName(e.region) << ", threshold " << e.thresholdPx << " px)\n";
    for (const auto& p : e.photos)
        std::cout << std::fixed << std::setprecision(2) << "  " << std::left << std::setw(10) << p.photo << " within "
                  << p.within << "/" << p.trials << "  median " << p.medianPx << " px  p90 " << p.p90Px << " px  max "
                  << p.maxPx << " px  " << p.meanSeconds << " s per refinement\n";
    std::cout << std::defaultfloat;
}

}  // namespace

Expected<json> runAlignmentBench(const AlignBenchArgs& a, const Job& job) {
    lab::AlignExperimentSpec spec;
    if (a.gpu) {
        auto raster = raster::IdRaster::onGpu(*a.gpu);
        if (!raster) return std::unexpected(raster.error());
        spec.raster = std::move(*raster);
    }
    if (!a.json) std::cout << "renders rasterised on the " << (a.gpu ? "GPU" : "CPU") << "\n";
    spec.starts = a.starts > 0 ? a.starts : (a.quick ? 3 : 20);
    spec.photos = a.photos;
    if (a.quick && spec.photos.empty()) spec.photos = {0};
    auto onTrial = [&](const lab::AlignTrial& t) {
        if (a.json) return;
        std::cout << std::fixed << std::setprecision(2) << "  " << t.photo << " start " << t.start << ": " << t.startPx
                  << " px → " << t.finalPx << " px" << (t.converged ? "" : " (not converged)") << ", MI "
                  << std::setprecision(4) << t.miBefore << " → " << t.miAfter << ", " << t.evaluations
                  << " renders, " << std::setprecision(1) << t.seconds << " s" << std::defaultfloat << std::endl;
    };
    // The region a user would pick: the whole frame for an object scanned whole, the overlap for
    // a photogrammetric scene mesh whose borders (sky, trees) do not match the photo.
    auto regionFor = [&](align::MiRegion fallback) {
        return a.region.empty() ? fallback : *align::parseMiRegion(a.region);
    };
    json out = json::array();
    if (a.scene.empty() || a.scene == "synthetic") {
        spec.refine.region = regionFor(align::MiRegion::Frame);
        const fs::path work = fs::temp_directory_path() / ("relume-bench-align-" + std::to_string(::getpid()));
        auto synthetic = lab::runSyntheticAlignment(a.dataDir / "meshes/bunny/bun_zipper_res2.ply", work, spec, job, onTrial);
        std::error_code ec;
        fs::remove_all(work, ec);
        if (!synthetic) return std::unexpected(synthetic.error());
        if (!a.json) printSummary(*synthetic);
        out.push_back(experimentJson(*synthetic, a.gpu ? "gpu" : "cpu"));
    }
    if (a.scene.empty() || a.scene == "sceaux") {
        spec.refine.region = regionFor(align::MiRegion::Overlap);
        const align::MiRefineOptions geometryRefine = spec.refine;
        for (const bool photos : {false, true}) {
            if (!a.against.empty() && a.against != "both" && (a.against == "photos") != photos) continue;
            spec.againstAlignedPhotos = photos;
            if (photos) spec.refine = align::miOptionsAgainstPhotos();
            else spec.refine = geometryRefine;
            auto real = lab::runSceauxAlignment(a.dataDir / "sceaux", spec, job, onTrial);
            if (!real) return std::unexpected(real.error());
            if (!a.json) printSummary(*real);
            out.push_back(experimentJson(*real, a.gpu ? "gpu" : "cpu"));
        }
    }
    return out;
}

}  // namespace relume::cli
