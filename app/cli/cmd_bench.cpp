// `relume bench`: the figures the foundation promises, measured. Accuracy: synthetic scenes with an
// exact cubic and a Lambert + GGX material, and real RTI sets, each run through the real pipeline.
// Speed (Google Benchmark, cmd_bench_speed.h): full refit, add-one-photo refit and projection of a
// photo, at the sizes (1M vertices, 114 photos, 24 MP) or smaller with --quick.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "cli_common.h"
#include "cmd_bench_align.h"
#include "cmd_bench_capture.h"
#include "cmd_bench_guide.h"
#include "cmd_bench_rti.h"
#include "cmd_bench_scale.h"
#include "cmd_bench_speed.h"
#include "fit/fitter.h"
#include "io/mesh_io.h"
#include "lab/experiments.h"
#include "synth/materials.h"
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
    std::string raw;   // capture: a camera RAW file
};

json experimentJson(const lab::ExperimentResult& r) {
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
    auto print = [&](const lab::ExperimentResult& r) {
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
        lab::SyntheticExperiment e{"exact-cubic-sphere", &mesh, &material, {}};
        e.spec.width = e.spec.height = a.quick ? 512 : 768;
        e.spec.sixteenBit = true;
        e.spec.chromeSphere = false;
        e.spec.photo.analyticObject = synth::Sphere{Eigen::Vector3d::Zero(), 1.0};
        e.spec.minElevationDeg = 5;
        auto r = lab::runSyntheticExperiment(work / "exact", e, model::ReflectanceModel::Cubic, {}, job);
        if (!r) return std::unexpected(r.error());
        print(*r);
    }
    // 2. Lambert + GGX bunny, 40 photos, 8-bit sRGB with a chrome sphere: both models and the
    //    per-vertex constant (mean colour) baseline.
    {
        auto data = dataFolder("meshes/bunny/bun_zipper_res2.ply");
        if (!data) return std::unexpected(data.error());
        auto loaded = io::loadMesh(*data / "meshes/bunny/bun_zipper_res2.ply");
        if (!loaded) return std::unexpected(loaded.error());
        const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
        lab::SyntheticExperiment e{"lambert-ggx-bunny", &loaded->mesh, &material, {}};
        e.spec.fitLights = 40;
        e.spec.controlLights = 6;
        struct Variant { model::ReflectanceModel m; int degree; bool automatic; };
        for (const Variant v : {Variant{model::ReflectanceModel::CosCubic, 3, false}, Variant{model::ReflectanceModel::Cubic, 3, false},
                                Variant{model::ReflectanceModel::Cubic, 0, false},
                                Variant{model::ReflectanceModel::CosCubic, 3, true}}) {
            fit::FitOptions fo;
            fo.maxDegree = v.degree;
            e.autoModel = v.automatic;
            auto r = lab::runSyntheticExperiment(work / "ggx", e, v.m, fo, job);
            if (!r) return std::unexpected(r.error());
            print(*r);
        }
    }
    // 3. Real RTI sets: relief by photometric stereo, every 8th photo held out.
    const std::vector<std::string> items = a.quick ? std::vector<std::string>{"item3"}
                                                   : std::vector<std::string>{"item1", "item2", "item3", "item5",
                                                                              "item6", "item8", "item9", "item12"};
    auto data = dataFolder("realrti/" + items.front());
    if (!data) return std::unexpected(data.error());
    for (const auto& item : items) {
        for (const auto m : {model::ReflectanceModel::CosCubic, model::ReflectanceModel::Cubic}) {
            auto r = lab::runRtiExperiment(work / ("rti-" + item), *data / "realrti" / item, m, 8, {}, job);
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
    result["speed"] = runSpeedBench({a.quick, a.json}, g);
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
        result["speed"] = runSpeedBench({a.quick, a.json}, g);
    }
    if (a.only.empty() || a.only == "align") {
        if (!a.json) std::cout << "== alignment (random starts refined by mutual information) ==\n";
        auto device = openDevice(g);  // outlives the experiment
        if (!device) return std::unexpected(device.error());
        auto data = dataFolder(a.scene == "synthetic" ? "meshes/bunny/bun_zipper_res2.ply" : "sceaux");
        if (!data) return std::unexpected(data.error());
        AlignBenchArgs args{a.quick, a.json, a.starts, a.photos, a.scene, a.region, a.against, *data,
                            device->context.get()};
        auto align = runAlignmentBench(args, makeJob(g));
        if (!align) return std::unexpected(align.error());
        result["align"] = *align;
    }
    // The guided-acquisition experiments: minutes of work, only when asked for.
    const fs::path work = a.work.empty() ? fs::temp_directory_path() / "relume-bench" : fs::path(a.work);
    if (a.only == "guide" || a.only == "propagation") {
        auto data = dataFolder("meshes/dragon");  // the full scene set: bunny and dragon
        if (!data) return std::unexpected(data.error());
        const GuideBenchArgs guideArgs{a.quick, a.json, a.scene, a.work.empty() ? fs::current_path() : fs::path(a.work),
                                       work, *data, a.maxPhotos, a.lamp};
        const bool guide = a.only == "guide";
        if (!a.json)
            std::cout << (guide ? "== guided acquisition (the mini-dome experiment) ==\n"
                                : "== sample propagation (fitted without and with) ==\n");
        auto r = guide ? runGuideBench(guideArgs, makeJob(g)) : runPropagationBench(guideArgs, makeJob(g));
        if (!r) return std::unexpected(r.error());
        result[a.only] = *r;
    }
    if (a.only == "capture") {  // a tethered shot's way, stage by stage: only when asked for
        if (!a.json) std::cout << "== capture (a shot on disk to the updated render; the camera's download) ==\n";
        auto capture = runCaptureBench({a.quick, a.json, a.raw, a.work.empty() ? fs::temp_directory_path() : fs::path(a.work)}, g);
        if (!capture) return std::unexpected(capture.error());
        result["capture"] = *capture;
    }
    if (a.only == "scale")  // the GPU out of core: minutes and many GB, only when asked for
        if (auto st = runScale(a, g, result); !st) return st;
    if (a.only == "rti") {  // minutes of work: only when asked for
        if (!a.json) std::cout << "== reflectance models on the real RTI sets (RTI protocol) ==\n";
        auto data = dataFolder("realrti");
        if (!data) return std::unexpected(data.error());
        RtiBenchArgs args{a.quick, a.json, a.items, work, *data};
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
                                        "or gpu (the GPU engine's figures in one run: speed, then scale, on the GPU),\n"
                                        "or capture (a shot on disk to the updated render at 1M vertices, 24 MP JPEG and\n"
                                        "--raw; the connected camera's download rate: scripts/bench-capture)")
        ->check(CLI::IsMember({"accuracy", "speed", "align", "guide", "propagation", "rti", "scale", "gpu", "capture"}));
    c->add_option("--raw", args->raw, "capture: a camera RAW file to time the RAW path on");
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
