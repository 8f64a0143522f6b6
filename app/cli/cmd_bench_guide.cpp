#include "cmd_bench_guide.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "io/mesh_io.h"
#include "lab/experiments.h"
#include "lab/guide_experiment.h"
#include "synth/materials.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Scene {
    std::string name;
    fs::path mesh;
};

std::vector<Scene> benchScenes(const GuideBenchArgs& a) {
    std::vector<Scene> scenes;
    if (a.scene.empty() || a.scene == "bunny")
        scenes.push_back({"bunny", a.data / "meshes/bunny" / (a.quick ? "bun_zipper_res4.ply" : "bun_zipper_res2.ply")});
    if (a.scene.empty() || a.scene == "dragon") scenes.push_back({"dragon", a.data / "meshes/dragon/dragon.ply"});
    return scenes;
}

}  // namespace

Expected<json> runPropagationBench(const GuideBenchArgs& a, const Job& job) {
    json out = json::array();
    for (const auto& scene : benchScenes(a)) {
        auto loaded = io::loadMesh(scene.mesh);
        if (!loaded) return std::unexpected(loaded.error());
        const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
        const synth::AcquisitionSpec spec = lab::propagationAcquisition(a.quick);
        if (!a.json)
            std::cerr << "propagation on the " << scene.name << " (" << loaded->mesh.vertexCount() << " vertices): "
                      << spec.fitLights << " fit and " << spec.controlLights << " control photos, "
                      << spec.width << "×" << spec.height << ", fitted without and with…" << std::endl;
        auto r = lab::runPropagationExperiment(a.work / ("propagation-" + scene.name), loaded->mesh, material,
                                                    spec, model::ReflectanceModel::CosCubic, job);
        if (!r) return std::unexpected(r.error());
        auto side = [](const lab::PropagationSide& s) {
            return json{{"seen", s.seen}, {"fitted", s.fitted}, {"unobserved", s.unobserved},
                        {"fitted_share", s.seen ? double(s.fitted) / s.seen : 0.0},
                        {"psnr_modelled_pixels", s.psnrModelled}, {"psnr_common_pixels", s.psnrCommon}};
        };
        out.push_back({{"scene", scene.name},
                       {"vertices", loaded->mesh.vertexCount()},
                       {"fit_photos", spec.fitLights},
                       {"control_photos", spec.controlLights},
                       {"without", side(r->without)},
                       {"with", side(r->with)},
                       {"receivers", r->receivers},
                       {"samples", r->samples},
                       {"iterations", r->iterations}});
        if (a.json) continue;
        for (const auto* s : {&r->without, &r->with})
            std::printf("%s %s propagation: %5.1f %% of %zu seen vertices fitted (%zu unobserved); control PSNR %.2f dB "
                        "on its modelled pixels, %.2f dB on the pixels both fits model\n",
                        scene.name.c_str(), s == &r->with ? "with   " : "without", s->seen ? 100.0 * s->fitted / s->seen : 0.0,
                        s->seen, s->unobserved, s->psnrModelled, s->psnrCommon);
        std::printf("%s: %zu samples borrowed by %zu vertices in %d passes\n", scene.name.c_str(), r->samples,
                    r->receivers, r->iterations);
    }
    return out;
}

// The hand-held loop's text figures: its curve beside the random median and the uniform order.
void printHandHeld(const std::string& scene, const lab::GuideExperimentSpec& spec, const lab::GuideResult& r) {
    std::printf("%s, hand-held lamp (%d reachable directions above %.0f°, the lamp %.0f° off the suggestion's nearest): "
                "every one gives %.2f dB; the lamp landed a median %.1f° from the suggestion\n"
                "  photos  hand-held  random median  uniform\n",
                scene.c_str(), spec.domeLights, spec.minElevationDeg, spec.handErrorDeg, r.allLightsPsnr,
                r.medianLampOffsetDeg);
    for (std::size_t k = 0; k < r.photos.size(); ++k)
        std::printf("  %6d  %9.2f  %13.2f  %7.2f\n", r.photos[k], r.curve("hand-held").psnr[k],
                    r.curve("random median").psnr[k], r.curve("uniform").psnr[k]);
}

Expected<json> runGuideBench(const GuideBenchArgs& a, const Job& job) {
    const auto scenes = benchScenes(a);
    json out = json::array();
    for (const auto& scene : scenes)
    for (const bool hand : {false, true}) {
        if ((hand && a.lamp == "dome") || (!hand && a.lamp == "hand")) continue;  // "both" or "": both
        auto loaded = io::loadMesh(scene.mesh);
        if (!loaded) return std::unexpected(loaded.error());
        const auto material = synth::LambertGgxMaterial::procedural(loaded->mesh);
        lab::GuideExperimentSpec spec;
        spec.name = scene.name;
        spec.mesh = &loaded->mesh;
        spec.material = &material;
        if (hand) {
            spec.lamp = lab::GuideExperimentSpec::Lamp::HandHeld;
            spec.domeLights = 300;  // the dense set of reachable directions, ~7° apart
        }
        if (a.quick) {
            spec.domeLights = hand ? 60 : 30;
            spec.maxPhotos = 12;
            spec.randomOrders = 2;
            spec.width = 160;
            spec.height = 120;
        }
        if (a.maxPhotos) spec.maxPhotos = std::min(a.maxPhotos, spec.domeLights);
        if (!a.json)
            std::cerr << "guide experiment on the " << scene.name << " (" << loaded->mesh.vertexCount() << " vertices): "
                      << (hand ? "a hand-held lamp over " : "") << spec.domeLights
                      << (hand ? " reachable directions, " : " dome lights, ") << spec.controlLights << " control photos, "
                      << spec.randomOrders << " random orders, up to " << spec.maxPhotos << " photos…" << std::endl;
        const std::string name = "guide-" + scene.name + (hand ? "-hand" : "");
        auto r = lab::runGuideExperiment(a.work / name, spec, job);
        if (!r) return std::unexpected(r.error());
        std::error_code ec;
        fs::create_directories(a.out, ec);
        const fs::path csv = a.out / (name + ".csv"), png = a.out / (name + ".png");
        if (auto st = lab::writeGuideCsv(csv, *r); !st) return std::unexpected(st.error());
        if (auto st = lab::writeGuidePlot(png, *r); !st) return std::unexpected(st.error());
        json curves = json::object();
        for (const auto& c : r->curves) curves[c.order] = c.psnr;
        json j = {{"scene", scene.name},
                  {"lamp", r->lamp},
                  {"median_lamp_offset_deg", r->medianLampOffsetDeg},
                  {"vertices", loaded->mesh.vertexCount()},
                  {"dome_lights", spec.domeLights},
                  {"control_photos", spec.controlLights},
                  {"photos", r->photos},
                  {"curves", curves},
                  {"all_lights_psnr", r->allLightsPsnr},
                  {"suggested_within_half_db", r->suggestedWithinHalfDb},
                  {"suggested_reflection_within_half_db", r->reflectionWithinHalfDb},
                  {"median_random_within_half_db", r->medianRandomWithinHalfDb},
                  {"uniform_within_half_db", r->uniformWithinHalfDb},
                  {"csv", csv.string()},
                  {"plot", png.string()}};
        out.push_back(j);
        if (a.json) continue;
        if (hand) {
            printHandHeld(scene.name, spec, *r);
            continue;
        }
        std::printf("%s: every %d dome lights give %.2f dB\n  photos  suggested  suggested (θ)  random median  uniform\n",
                    scene.name.c_str(), spec.domeLights, r->allLightsPsnr);
        for (std::size_t k = 0; k < r->photos.size(); ++k)
            std::printf("  %6d  %9.2f  %13.2f  %13.2f  %7.2f\n", r->photos[k], r->curve("suggested").psnr[k],
                        r->curve("suggested reflection").psnr[k], r->curve("random median").psnr[k],
                        r->curve("uniform").psnr[k]);
        auto when = [](int n) { return n ? std::to_string(n) + " photos" : std::string("not within the run"); };
        std::printf("  within 0.5 dB of all lights: suggested %s, suggested (θ) %s, random median %s, uniform %s\n  %s, %s\n",
                    when(r->suggestedWithinHalfDb).c_str(), when(r->reflectionWithinHalfDb).c_str(),
                    when(r->medianRandomWithinHalfDb).c_str(),
                    when(r->uniformWithinHalfDb).c_str(), csv.string().c_str(), png.string().c_str());
    }
    return out;
}

}  // namespace relume::cli
