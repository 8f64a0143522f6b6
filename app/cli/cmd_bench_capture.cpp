// `relume bench --only capture`: a shot on disk to the updated render (register, light, projection,
// refit, render) at 1M vertices for a 24-megapixel JPEG and for a camera RAW, stage by stage; and,
// where a camera is connected (scripts/bench-capture puts the virtual one in front), the download
// rate and the time from trigger to registered photo.
#include "cmd_bench_capture.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <mutex>
#include <iomanip>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "calib/sphere_outline.h"
#include "capture/camera_thread.h"
#include "capture/gphoto_camera.h"
#include "capture/staging.h"
#include "cli_common.h"
#include "io/camera_json.h"
#include "io/image_io.h"
#include "io/ply_export.h"
#include "pipeline/shot_processor.h"
#include "pipeline/view_setup.h"
#include "synth/photo_renderer.h"
#include "synth/shapes.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

// A photo of the size with a chrome sphere in it, as a camera writes it (sRGB JPEG, quality 95).
cv::Mat spherePhoto(int width, int height) {
    const model::Camera camera = synth::lookAtCamera({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, width, height, 40);
    synth::SyntheticPhotoOptions options;
    options.sphere = synth::Sphere{{0.8, -0.5, 10}, 0.25};
    options.sphereSamples = 1;
    const synth::CoefficientMaterial nothing(model::ReflectanceModel::Cubic, {});
    return synth::renderSyntheticPhoto(model::Mesh{}, nothing, camera, Eigen::Vector3d(0.2, 0.3, -0.93).normalized(),
                                       options);
}

struct ShotFigures {
    std::vector<double> registered, light, projection, refit, render;
    json toJson() const {
        return {{"register", median(registered)}, {"light", median(light)}, {"projection", median(projection)},
                {"refit", median(refit)}, {"render", median(render)},
                {"total", median(registered) + median(light) + median(projection) + median(refit) + median(render)}};
    }
};

void printFigures(const std::string& what, const json& f) {
    std::cout << std::fixed << std::setprecision(3) << what << ": register " << f["register"].get<double>() << " s, light "
              << f["light"].get<double>() << " s, projection " << f["projection"].get<double>() << " s, refit "
              << f["refit"].get<double>() << " s, render " << f["render"].get<double>() << " s = "
              << f["total"].get<double>() << " s\n";
}

// A project on the workload's mesh with one view of the photo's size, its sphere outline set.
Expected<pipeline::Session> benchProject(const fs::path& folder, const fs::path& meshFile, const model::Mesh& mesh,
                                         int width, int height, const std::vector<calib::SphereOutline>& spheres) {
    fs::remove_all(folder);
    auto s = pipeline::Session::create(folder, meshFile);
    if (!s) return s;
    const model::Camera camera = synth::frameMesh(mesh, {0, 0, 1}, {0, 1, 0}, width, height, 40, 0.9);
    const fs::path cameraFile = folder.parent_path() / (folder.stem().string() + "-camera.json");
    if (auto st = io::writeCameraFile(cameraFile, camera); !st) return std::unexpected(st.error());
    pipeline::NewView v{cameraFile, {}, {}, "front"};
    if (auto added = pipeline::addView(*s, v); !added) return std::unexpected(added.error());
    if (!spheres.empty())
        if (auto st = s->setSpheres(0, spheres); !st) return std::unexpected(st.error());
    return s;
}

// Stages a copy of `photo` as a finished download would be, and runs it through the processor.
Expected<pipeline::ShotReport> oneShot(pipeline::Session& s, pipeline::ShotProcessor& processor, const fs::path& photo,
                                       const std::string& name, const Job& job) {
    fs::create_directories(capture::incomingFolder(s.folder()));
    const fs::path staged = capture::incomingFolder(s.folder()) / name;
    fs::copy_file(photo, staged, fs::copy_options::overwrite_existing);
    const auto t = Clock::now();
    auto id = s.registerCapture(0, staged, name);
    if (!id) return std::unexpected(id.error());
    const double reg = std::chrono::duration<double>(Clock::now() - t).count();
    pipeline::ShotReport r = processor.process(*id, job);
    r.times.registered = reg;
    return r;
}

Expected<json> jpegFigures(const CaptureBenchArgs& a, const fs::path& work, const model::Mesh& mesh,
                           const fs::path& meshFile, const Job& job) {
    const int w = a.quick ? 2000 : 6000, h = a.quick ? 1333 : 4000;
    std::cerr << "preparing a " << w << "×" << h << " JPEG with a chrome sphere…" << std::endl;
    cv::Mat linear = spherePhoto(w, h);
    auto outlines = calib::detectSpheres(linear);
    if (!outlines || outlines->empty()) return fail("the bench's chrome sphere was not found");
    // Around the sphere a textured grey, as a real object's photo has: the projection keeps its
    // samples, and the JPEG has a photo's entropy (its size and decode time are a real shot's).
    cv::Mat texture(linear.size(), linear.type());
    cv::randn(texture, cv::Scalar::all(0.12), cv::Scalar::all(0.05));
    cv::GaussianBlur(texture, texture, {0, 0}, 0.7);
    cv::max(linear, texture, linear);
    const fs::path jpeg = work / "shot.jpg";
    cv::Mat bgr;
    cv::cvtColor(io::toSrgb8(linear), bgr, cv::COLOR_RGB2BGR);
    cv::imwrite(jpeg.string(), bgr, {cv::IMWRITE_JPEG_QUALITY, 95});
    auto s = benchProject(work / "jpeg.relume", meshFile, mesh, w, h, *outlines);
    if (!s) return std::unexpected(s.error());
    pipeline::ShotProcessor processor(*s, {true, 1600, std::nullopt, false});
    ShotFigures f;
    const int shots = a.quick ? 3 : 4;
    for (int i = 0; i < shots; ++i) {
        auto r = oneShot(*s, processor, jpeg, "DSC_" + std::to_string(1000 + i) + ".JPG", job);
        if (!r) return std::unexpected(r.error());
        if (!r->status) return std::unexpected(r->status.error());
        if (i == 0) continue;  // the first builds the moments' storage
        f.registered.push_back(r->times.registered);
        f.light.push_back(r->times.light);
        f.projection.push_back(r->times.projection);
        f.refit.push_back(r->times.refit);
        f.render.push_back(r->times.render);
    }
    json out = f.toJson();
    out["photo"] = {{"width", w}, {"height", h}, {"bytes", fs::file_size(jpeg)}};
    return out;
}

// The RAW path on a real camera's file: the same stages, LibRaw instead of the JPEG decoder. Its
// light is set by hand after the sphere search (the real photo holds no chrome sphere).
Expected<json> rawFigures(const CaptureBenchArgs& a, const fs::path& work, const model::Mesh& mesh,
                          const fs::path& meshFile, const Job& job) {
    auto probe = io::loadLinearImage(a.raw);
    if (!probe) return std::unexpected(probe.error());
    const int w = probe->rgb.cols, h = probe->rgb.rows;
    const calib::SphereOutline somewhere{{w * 0.5, h * 0.5}, h * 0.05, h * 0.05, 0};
    auto s = benchProject(work / "raw.relume", meshFile, mesh, w, h, {somewhere});
    if (!s) return std::unexpected(s.error());
    pipeline::ShotProcessor processor(*s, {true, 1600, std::nullopt, false});
    ShotFigures f;
    const int shots = a.quick ? 2 : 3;
    for (int i = 0; i < shots; ++i) {
        const std::string name = "IMG_" + std::to_string(1000 + i) + a.raw.extension().string();
        fs::create_directories(capture::incomingFolder(s->folder()));
        const fs::path staged = capture::incomingFolder(s->folder()) / name;
        fs::copy_file(a.raw, staged, fs::copy_options::overwrite_existing);
        auto t = Clock::now();
        auto id = s->registerCapture(0, staged, name);
        if (!id) return std::unexpected(id.error());
        const double reg = std::chrono::duration<double>(Clock::now() - t).count();
        t = Clock::now();
        io::LinearImage decoded;
        (void)s->captureLight(*id, &decoded, job);  // decode + highlight search, as for any shot
        const double light = std::chrono::duration<double>(Clock::now() - t).count();
        if (auto st = s->setLight(*id, Eigen::Vector3d(0.3, 0.4, 0.87).normalized()); !st) return std::unexpected(st.error());
        // The projection, refit and render of the processor, from the decoded RAW.
        t = Clock::now();
        auto fitted = s->ingest(*id, job, &decoded.rgb);
        if (!fitted) return std::unexpected(fitted.error());
        const double ingest = std::chrono::duration<double>(Clock::now() - t).count();
        t = Clock::now();
        const model::Camera view = s->project().views[0].camera.scaled(1600.0 / std::max(w, h));
        (void)s->renderRelit(*fitted, view, *model::worldLight(s->project(), *s->project().findPhoto(*id)), {}, job);
        const double render = std::chrono::duration<double>(Clock::now() - t).count();
        if (i == 0) continue;
        f.registered.push_back(reg);
        f.light.push_back(light);
        f.projection.push_back(ingest);  // projection and refit together here
        f.refit.push_back(0);
        f.render.push_back(render);
    }
    json out = f.toJson();
    out["photo"] = {{"file", a.raw.filename().string()}, {"width", w}, {"height", h}, {"bytes", fs::file_size(a.raw)}};
    out["note"] = "projection includes the refit";
    return out;
}

// The camera connected (the virtual one under scripts/bench-capture): download rate and the time
// from trigger to registered, through the camera thread.
Expected<json> cameraFigures(const CaptureBenchArgs& a, const fs::path& work, const model::Mesh& mesh,
                             const fs::path& meshFile) {
    // The virtual camera serves what $VCAMERADIR holds: the bench's 24-megapixel JPEG unless told.
    if (!std::getenv("VCAMERADIR")) {
        fs::create_directories(work / "vcamera/DCIM");
        fs::copy_file(work / "shot.jpg", work / "vcamera/DCIM/shot.jpg", fs::copy_options::overwrite_existing);
        ::setenv("VCAMERADIR", (work / "vcamera").c_str(), 1);
    }
    auto found = capture::gphotoDriver()->detect();
    if (!found || found->empty()) return json(nullptr);
    auto s = benchProject(work / "camera.relume", meshFile, mesh, 640, 480, {});
    if (!s) return std::unexpected(s.error());
    std::mutex m;
    std::condition_variable cv;
    std::vector<capture::CaptureEvent> events;
    capture::CameraThread camera(capture::gphotoDriver(), s->folder(), 0, [&](const capture::CaptureEvent& e) {
        std::lock_guard lock(m);
        events.push_back(e);
        cv.notify_all();
    });
    const auto waitFor = [&](auto pred) {
        std::unique_lock lock(m);
        return cv.wait_for(lock, std::chrono::seconds(30), [&] { return std::any_of(events.begin(), events.end(), pred); });
    };
    camera.connect();
    if (!waitFor([](const auto& e) { return std::holds_alternative<capture::CameraConnected>(e) ||
                                            std::holds_alternative<capture::ConnectFailed>(e); }))
        return fail("the camera did not answer");
    std::string model;
    {
        std::lock_guard lock(m);
        for (const auto& e : events) {
            if (auto* f = std::get_if<capture::ConnectFailed>(&e)) return std::unexpected(f->error);
            if (auto* c = std::get_if<capture::CameraConnected>(&e)) model = c->camera.model;
        }
    }
    std::vector<double> rates, toRegistered, bytes;
    const int shots = a.quick ? 3 : 6;
    for (int i = 0; i < shots; ++i) {
        {
            std::lock_guard lock(m);
            events.clear();
        }
        const auto t = Clock::now();
        camera.shoot();
        // Registered the moment its file arrives, as a capture run does (the shot's quiet period after).
        if (!waitFor([](const auto& e) { return std::holds_alternative<capture::FileArrived>(e); }))
            return fail("the shot brought no file");
        capture::FileArrived arrived;
        {
            std::lock_guard lock(m);
            for (const auto& e : events)
                if (auto* f = std::get_if<capture::FileArrived>(&e)) arrived = *f;
        }
        if (!arrived.outcome.staged) return std::unexpected(arrived.outcome.staged.error());
        auto id = s->registerCapture(0, arrived.outcome.staged->path, arrived.outcome.staged->originalName);
        if (!id) return std::unexpected(id.error());
        toRegistered.push_back(std::chrono::duration<double>(Clock::now() - t).count());
        rates.push_back(arrived.outcome.staged->bytes / arrived.outcome.staged->seconds / 1e6);
        bytes.push_back(static_cast<double>(arrived.outcome.staged->bytes));
        if (!waitFor([](const auto& e) { return std::holds_alternative<capture::ShotFinished>(e); }))
            return fail("a shot did not finish");
    }
    return json{{"camera", model}, {"shots", rates.size()}, {"bytes", median(bytes)},
                {"download_mb_per_s", median(rates)}, {"trigger_to_registered_s", median(toRegistered)},
                {"note", "trigger to registered: the exposure, the download (size check, fsync, rename) and the journal"}};
}

}  // namespace

Expected<json> runCaptureBench(const CaptureBenchArgs& a, const GlobalOptions& g) {
    const fs::path work = a.work / "relume-bench-capture";
    fs::create_directories(work);
    const int side = a.quick ? 317 : 1000;
    std::cerr << "preparing the capture workload: " << side * side << " vertices…" << std::endl;
    const model::Mesh mesh = synth::makeWavyGrid(side, side);
    const fs::path meshFile = work / "grid.ply";
    if (auto st = io::writeMeshPly(meshFile, mesh); !st) return std::unexpected(st.error());
    const Job job({}, nullptr, g.threads);
    json out = {{"vertices", mesh.vertexCount()}, {"threads", job.threads()}};
    auto jpeg = jpegFigures(a, work, mesh, meshFile, job);
    if (!jpeg) return std::unexpected(jpeg.error());
    out["jpeg"] = *jpeg;
    if (!a.json) printFigures("JPEG " + std::to_string((*jpeg)["photo"]["width"].get<int>()) + "×" +
                                  std::to_string((*jpeg)["photo"]["height"].get<int>()),
                              *jpeg);
    out["raw"] = nullptr;
    if (!a.raw.empty()) {
        auto raw = rawFigures(a, work, mesh, meshFile, job);
        if (!raw) return std::unexpected(raw.error());
        out["raw"] = *raw;
        if (!a.json) printFigures("RAW " + a.raw.filename().string() + " " + std::to_string((*raw)["photo"]["width"].get<int>()) +
                                      "×" + std::to_string((*raw)["photo"]["height"].get<int>()) + " (projection includes the refit)",
                                  *raw);
    } else if (!a.json) {
        std::cout << "RAW: not measured (give a camera RAW file with --raw)\n";
    }
    auto camera = cameraFigures(a, work, mesh, meshFile);
    if (!camera) return std::unexpected(camera.error());
    out["camera"] = *camera;
    if (!a.json) {
        if (camera->is_null())
            std::cout << "camera: none connected (scripts/bench-capture runs this with the virtual camera)\n";
        else
            std::cout << std::setprecision(2) << "camera " << (*camera)["camera"].get<std::string>() << ": download "
                      << (*camera)["download_mb_per_s"].get<double>() << " MB/s for "
                      << (*camera)["bytes"].get<double>() / 1e6 << " MB files, trigger to registered "
                      << (*camera)["trigger_to_registered_s"].get<double>() << " s\n";
    }
    fs::remove_all(work);
    return out;
}

}  // namespace relume::cli
