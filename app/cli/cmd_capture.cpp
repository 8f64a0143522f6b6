// `relume camera list|config` and `relume capture`: the tethered camera (lib/capture) from the
// command line. The camera lives on its own thread; this thread owns the project.
#include <poll.h>
#include <unistd.h>

#include <cstdio>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "capture/camera_thread.h"
#include "pipeline/capture_run.h"
#include "capture/gphoto_camera.h"
#include "capture/watch_folder.h"
#include "cli_common.h"
#include "cli_json.h"
#include "model/light.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;
using namespace std::chrono_literals;

namespace {

json cameraInfoJson(const capture::CameraInfo& c) {
    return {{"model", c.model}, {"port", c.port}, {"serial", c.serial}, {"key", c.key()}};
}

json settingJson(const capture::CameraSetting& s) {
    static const char* kinds[] = {"choice", "text", "range", "toggle"};
    json j = {{"key", s.key}, {"name", s.name}, {"label", s.label}, {"kind", kinds[static_cast<int>(s.kind)]},
              {"value", s.value}, {"read_only", s.readOnly}};
    if (s.kind == capture::CameraSetting::Kind::Choice) j["choices"] = s.choices;
    if (s.kind == capture::CameraSetting::Kind::Range) j["range"] = {s.min, s.max, s.step};
    return j;
}

json stateJson(const capture::CameraState& st) {
    json j = {{"has_card", st.hasCard}};
    j["battery"] = st.battery ? json(*st.battery) : json(nullptr);
    j["shots_left"] = st.shotsLeft ? json(*st.shotsLeft) : json(nullptr);
    j["free_bytes"] = st.freeBytes ? json(*st.freeBytes) : json(nullptr);
    return j;
}

std::string fixed(double v, int digits = 2) {
    std::ostringstream o;
    o << std::fixed << std::setprecision(digits) << v;
    return o.str();
}

// --- camera list ---------------------------------------------------------------------------------

Status runList(bool asJson) {
    auto driver = capture::gphotoDriver();
    auto found = driver->detect();
    if (!found) return std::unexpected(found.error());
    if (asJson) {
        json list = json::array();
        for (const auto& c : *found) list.push_back(cameraInfoJson(c));
        printJson({{"cameras", list}});
        return {};
    }
    if (found->empty()) {
        std::cout << "no camera found: connect it by USB, switch it on and set it to PTP (or 'PC') mode if it asks\n";
        return {};
    }
    for (const auto& c : *found)
        std::cout << c.key() << "  " << c.model << (c.serial.empty() ? "  (no serial: another program may hold it)" : "")
                  << "\n";
    return {};
}

// --- camera config -------------------------------------------------------------------------------

struct ConfigArgs {
    std::string camera;
    std::vector<std::string> sets;
    bool json = false;
};

Status runConfig(const ConfigArgs& a) {
    std::vector<std::pair<std::string, std::string>> sets;
    for (const auto& s : a.sets) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0)
            return fail(ErrorCode::InvalidArgument, "--set " + s + ": give KEY=VALUE, e.g. --set iso=200");
        sets.emplace_back(s.substr(0, eq), s.substr(eq + 1));
    }
    // The camera thread's rule holds here too: one thread calls the camera (this one, alone).
    auto driver = capture::gphotoDriver();
    auto found = driver->detect();
    if (!found) return std::unexpected(found.error());
    auto chosen = capture::chooseCamera(*found, a.camera);
    if (!chosen) return std::unexpected(chosen.error());
    auto camera = driver->open(*chosen);
    if (!camera) return std::unexpected(camera.error());
    for (const auto& [key, value] : sets) {  // one at a time, each a single-setting write
        if (auto st = (*camera)->setSetting(key, value); !st)
            return failWithContext(st.error(), "--set " + key + "=" + value + ": ");
        if (!a.json) std::cout << "set " << key << " = " << value << "\n";
    }
    json settings = json::array();
    std::vector<std::string> missing;
    for (const auto& key : capture::operatorSettingKeys()) {
        auto s = (*camera)->setting(key);
        if (s) settings.push_back(settingJson(*s));
        else missing.push_back(key);
    }
    auto state = (*camera)->state();
    if (a.json) {
        printJson({{"camera", cameraInfoJson((*camera)->info())},
                   {"settings", settings},
                   {"not_offered", missing},
                   {"state", state ? stateJson(*state) : json(nullptr)}});
        return {};
    }
    std::cout << (*camera)->info().model << " (" << (*camera)->info().key() << ")\n";
    for (const auto& s : settings) {
        std::cout << "  " << std::left << std::setw(13) << s["key"].get<std::string>() << std::setw(14)
                  << s["value"].get<std::string>();
        if (s.contains("choices")) {
            std::string list;
            int n = 0;
            for (const auto& c : s["choices"]) {
                if (n++ == 12) {
                    list += ", ... (" + std::to_string(s["choices"].size()) + " in all; --json lists them)";
                    break;
                }
                list += (list.empty() ? "" : ", ") + c.get<std::string>();
            }
            std::cout << "  [" << list << "]";
        }
        if (s["read_only"].get<bool>()) std::cout << "  (read-only)";
        std::cout << "\n";
    }
    for (const auto& m : missing) std::cout << "  " << std::left << std::setw(13) << m << "not offered by this camera\n";
    if (state) {
        std::cout << "  battery      " << state->battery.value_or("not reported") << "\n";
        std::cout << "  shots left   " << (state->shotsLeft ? std::to_string(*state->shotsLeft) : "not reported")
                  << (state->hasCard ? "" : " (no card)") << "\n";
    }
    return {};
}

// --- capture -------------------------------------------------------------------------------------

struct CaptureArgs {
    std::string project, view, camera, watch, render;
    int count = 0;
    bool autoShoot = false, noSuggest = false, json = false;
};

json shotJson(const pipeline::ShotReport& r, const pipeline::Session& s) {
    json j = {{"event", "shot"}, {"photo", r.photoId}, {"file", r.file}, {"bytes", r.bytes}};
    json light = nullptr;
    if (r.light) {
        light = {{"status", model::lightStatusName(r.light->status)}, {"confidence", r.light->confidence}};
        if (r.light->lightLp) {
            const auto ae = model::azimuthElevation(*r.light->lightLp);
            light["azimuth_deg"] = ae.azimuthDeg;
            light["elevation_deg"] = ae.elevationDeg;
            light["light_lp"] = {r.light->lightLp->x(), r.light->lightLp->y(), r.light->lightLp->z()};
        }
        if (!r.light->message.empty()) light["message"] = r.light->message;
    }
    j["light"] = light;
    j["seconds"] = {{"download", r.times.download}, {"register", r.times.registered}, {"light", r.times.light},
                    {"projection", r.times.projection}, {"refit", r.times.refit}, {"render", r.times.render},
                    {"suggest", r.times.suggest}, {"total", r.times.total()}};
    j["coverage"] = r.coverage ? coverageJson({*r.coverage})[0] : json(nullptr);
    j["next_light"] = r.next ? json{{"azimuth_deg", r.next->azimuthDeg}, {"elevation_deg", r.next->elevationDeg}} : json(nullptr);
    j["error"] = r.status ? json(nullptr) : json(r.status.error().message);
    j["notes"] = r.notes;
    j["photos"] = s.project().photos.size();
    return j;
}

void printShot(const pipeline::ShotReport& r) {
    std::cout << r.file << "  (photo " << r.photoId << ")";
    if (r.light && r.light->lightLp) {
        const auto ae = model::azimuthElevation(*r.light->lightLp);
        std::cout << "  light az " << fixed(ae.azimuthDeg, 1) << "° el " << fixed(ae.elevationDeg, 1) << "° ("
                  << model::lightStatusName(r.light->status) << ")";
    } else if (r.light) {
        std::cout << "  light " << model::lightStatusName(r.light->status);
    }
    std::cout << "\n  seconds: download " << fixed(r.times.download) << ", register " << fixed(r.times.registered, 3)
              << ", light " << fixed(r.times.light) << ", projection " << fixed(r.times.projection) << ", refit "
              << fixed(r.times.refit) << ", render " << fixed(r.times.render) << ", suggestion " << fixed(r.times.suggest)
              << "\n";
    if (r.coverage) std::cout << "  coverage: " << r.coverage->verdict << "\n";
    if (r.next) std::cout << "  next light: az " << fixed(r.next->azimuthDeg, 0) << "° el " << fixed(r.next->elevationDeg, 0) << "°\n";
    if (!r.status) std::cout << "  error: " << r.status.error().message << "\n";
    for (const auto& n : r.notes) std::cout << "  note: " << n << "\n";
    std::cout.flush();
}

// Emits either a JSON line or a line of text for the user.
struct Printer {
    bool json;
    void event(const nlohmann::json& j, const std::string& text) const {
        if (json) {
            std::cout << j.dump() << "\n";
        } else if (!text.empty()) {
            std::cout << text << "\n";
        }
        std::cout.flush();
    }
};

// A line on standard input (Enter) asks for a shot; "q" or end of input ends an interactive capture.
// Read from the descriptor itself, not through std::cin: lines a pipe sends at once would sit in
// the stream's buffer, where poll() cannot see them.
enum class Key { None, Shoot, Quit };
class Keys {
public:
    Key next() {
        if (m_buffer.find('\n') == std::string::npos && !m_eof) {
            pollfd p{STDIN_FILENO, POLLIN, 0};
            if (::poll(&p, 1, 0) > 0) {
                char chunk[256];
                const ssize_t n = ::read(STDIN_FILENO, chunk, sizeof chunk);
                if (n <= 0) m_eof = true;
                else m_buffer.append(chunk, static_cast<std::size_t>(n));
            }
        }
        const auto end = m_buffer.find('\n');
        if (end == std::string::npos) return m_eof ? Key::Quit : Key::None;
        const std::string line = m_buffer.substr(0, end);
        m_buffer.erase(0, end + 1);
        return line == "q" || line == "quit" ? Key::Quit : Key::Shoot;
    }

private:
    std::string m_buffer;
    bool m_eof = false;
};

Status runCapture(const CaptureArgs& a, const GlobalOptions& g) {
    if (a.count < 0) return fail(ErrorCode::InvalidArgument, "--count cannot be negative");
    if (!a.watch.empty() && (!a.camera.empty() || a.autoShoot))
        return fail(ErrorCode::InvalidArgument, "--watch takes files from a folder: --camera and --auto do not apply");
    if (a.autoShoot && a.count == 0)
        return fail(ErrorCode::InvalidArgument, "--auto shoots without pause: give --count, how many shots");
    auto device = openDevice(g);
    if (!device) return std::unexpected(device.error());
    auto s = openSession(a.project, Access::Write, g);
    if (!s) return std::unexpected(s.error());
    if (auto st = useDevice(*s, *device, g); !st) return st;
    auto view = s->resolveView(a.view);
    if (!view) return std::unexpected(view.error());
    s->subscribe(noticePrinter());
    const Printer out{a.json};
    const Job job = makeJob(g);

    pipeline::ShotOptions options;
    options.suggest = !a.noSuggest;
    if (!a.render.empty()) {
        if (auto st = s->checkOutput(a.render, "--render"); !st) return st;
        options.renderTo = fs::path(a.render);
    }
    std::optional<Error> fatal;  // the project refused a shot: stop, the file waits in incoming/
    pipeline::RunOutput output;
    output.shot = [&](const pipeline::ShotReport& r) {
        if (a.json) out.event(shotJson(r, *s), "");
        else printShot(r);
    };
    output.notRegistered = [&](const capture::StagedFile& f, const Error& e) {
        // The project refused it (a full disk, a read-only folder): the file stays staged in
        // incoming/ and is registered at the next start.
        out.event({{"event", "not_registered"}, {"file", f.originalName}, {"staged", f.path.string()}, {"error", e.message}},
                  "relume: error: " + f.originalName + " was downloaded but not registered: " + e.message +
                      " (it waits in " + f.path.string() + ")");
        if (!fatal) fatal = e;
    };
    output.skipped = [&](int photo, const std::string& note) {
        out.event({{"event", "skipped"}, {"photo", photo}, {"note", note}}, "  note: " + note);
    };
    pipeline::CaptureRun run(*s, options, output);
    const capture::Recovery recovered = run.recover();
    if (!recovered.complete.empty() || !recovered.partialsRemoved.empty()) {
        json files = json::array();
        for (const auto& f : recovered.complete) files.push_back(f.originalName);
        out.event({{"event", "recovered"}, {"files", files}, {"partials_removed", recovered.partialsRemoved}},
                  "recovered " + std::to_string(recovered.complete.size()) + " complete shot(s) an earlier capture left, " +
                      std::to_string(recovered.partialsRemoved.size()) + " cut-off download(s) removed");
        run.handle(capture::ShotFinished{-1, 0, {}, 0}, job);
    }

    if (!a.watch.empty()) {
        std::set<std::string> taken;
        for (const auto& p : s->project().photos) taken.insert(p.originalName);
        capture::WatchFolder watch(a.watch, taken);
        out.event({{"event", "watching"}, {"folder", a.watch}},
                  "watching " + a.watch + " for new photos" + (a.count ? "" : " (Ctrl-C to stop)"));
        int takenNow = 0;
        while (!cancelFlag() && (a.count == 0 || takenNow < a.count)) {
            auto files = watch.poll();
            if (!files) return std::unexpected(files.error());
            int batch = 0;
            for (const auto& f : *files) {
                if (a.count && takenNow >= a.count) break;
                auto staged = capture::copyToProject(f, s->folder(), *view);
                if (!staged) {
                    if (staged.error().code == ErrorCode::DiskFull) return std::unexpected(staged.error());
                    out.event({{"event", "file_failed"}, {"file", f.filename().string()}, {"error", staged.error().message}},
                              "relume: warning: " + staged.error().message);
                    continue;
                }
                ++takenNow;
                ++batch;
                run.handle(capture::FileArrived{0, {{"", f.filename().string()}, std::move(*staged), false}}, job);
                if (fatal) return std::unexpected(*fatal);
            }
            // The files that became complete together are one batch: a RAW+JPEG pair pairs up.
            if (batch > 0) run.handle(capture::ShotFinished{0, batch, {}, 0}, job);
            std::this_thread::sleep_for(200ms);
        }
        out.event({{"event", "done"}, {"shots", takenNow}, {"photos", run.processed()}},
                  std::to_string(takenNow) + " file(s) taken from " + a.watch + ", " + std::to_string(run.processed()) +
                      " photo(s) processed");
        return {};
    }

    pipeline::Inbox inbox;
    capture::CameraThread camera(capture::gphotoDriver(), s->folder(), *view,
                                 [&](const capture::CaptureEvent& e) { inbox.push(e); });
    camera.connect(a.camera);
    // --count counts shots (a RAW+JPEG pair is one; a shot that failed counts, it was reported),
    // triggered here or with the camera's button.
    int shotsAsked = 0, triggeredDone = 0, buttonDone = 0;
    bool connected = false, quit = false;
    Keys keys;
    const auto askShot = [&] {
        ++shotsAsked;
        camera.shoot();
    };
    while (!cancelFlag() && !quit) {
        for (auto& e : inbox.take(100ms)) {
            if (auto* c = std::get_if<capture::CameraConnected>(&e)) {
                connected = true;
                out.event({{"event", c->reconnected ? "reconnected" : "connected"}, {"camera", cameraInfoJson(c->camera)},
                           {"target", c->targetNote}},
                          (c->reconnected ? "camera back: " : "connected to ") + c->camera.model + " (" + c->camera.key() +
                              "); " + c->targetNote +
                              (c->reconnected ? "" : a.autoShoot ? "" : "\npress Enter to shoot (or use the camera's button); q to stop"));
                if (a.autoShoot && shotsAsked == 0) askShot();
            } else if (auto* f = std::get_if<capture::ConnectFailed>(&e)) {
                return std::unexpected(f->error);
            } else if (auto* l = std::get_if<capture::CameraLost>(&e)) {
                connected = false;
                out.event({{"event", "camera_lost"}, {"error", l->error.message}},
                          "relume: warning: " + l->error.message + "\n  waiting for the camera to come back (Ctrl-C to stop)");
            } else if (auto* fa = std::get_if<capture::FileArrived>(&e)) {
                if (!fa->outcome.staged)
                    out.event({{"event", "file_failed"}, {"file", fa->outcome.file.path()}, {"error", fa->outcome.staged.error().message}},
                              "relume: warning: " + fa->outcome.staged.error().message);
            } else if (auto* sf = std::get_if<capture::ShotFinished>(&e)) {
                if (sf->shot > 0) ++triggeredDone;
                if (sf->shot == 0) ++buttonDone;
                if (!sf->status)
                    out.event({{"event", "shot_failed"}, {"shot", sf->shot}, {"error", sf->status.error().message},
                               {"files_kept", sf->files}},
                              "relume: warning: shot " + std::to_string(sf->shot) + ": " + sf->status.error().message);
            }
            run.handle(e, job);
            if (fatal) return std::unexpected(*fatal);
        }
        const int shots = triggeredDone + buttonDone;
        if (a.count > 0 && shots >= a.count) break;
        if (a.autoShoot && connected && triggeredDone == shotsAsked && shots < a.count) askShot();
        if (!a.autoShoot && connected) {
            const Key k = keys.next();
            if (k == Key::Shoot) askShot();
            if (k == Key::Quit) quit = true;
        }
    }
    out.event({{"event", "done"}, {"shots", triggeredDone + buttonDone}, {"photos", run.processed()}},
              std::to_string(triggeredDone + buttonDone) + " shot(s), " + std::to_string(run.processed()) +
                  " photo(s) processed into view \"" + s->project().views[*view].name + "\"");
    return {};
}

}  // namespace

void addTetherCommands(CLI::App& camera, CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto listJson = std::make_shared<bool>(false);
    auto* list = camera.add_subcommand("list", "the cameras connected by USB (model, port, serial; the key --camera takes)");
    list->add_flag("--json", *listJson, "print {\"cameras\": [{model, port, serial, key}]}");
    list->callback([listJson, &code] { code = runCommand([&] { return runList(*listJson); }); });

    auto cfg = std::make_shared<ConfigArgs>();
    auto* config = camera.add_subcommand("config", "show the camera's settings (ISO, shutter, aperture, format, white "
                                                   "balance, capture target), battery and shots left; change them with --set");
    config->add_option("--camera", cfg->camera, "the camera's key, serial, port or model (needed with several)");
    config->add_option("--set", cfg->sets,
                       "KEY=VALUE, applied one at a time in order; keys: iso, shutter, aperture, format, whitebalance, "
                       "target, or a driver's own name")
        ->expected(1)
        ->take_all();
    config->add_flag("--json", cfg->json, "print {camera, settings: [{key, name, label, kind, value, choices}], state}");
    config->footer("Examples:\n  relume camera config\n  relume camera config --set iso=100 --set shutter=1/60 --set format=RAW\n"
                   "A value the camera does not take is refused with the values it takes; the settings before it stay set.");
    config->callback([cfg, &code] { code = runCommand([&] { return runConfig(*cfg); }); });

    auto cap = std::make_shared<CaptureArgs>();
    auto* c = app.add_subcommand("capture", "shoot into a view with the tethered camera (or take photos from a watch "
                                            "folder): each shot downloaded, verified, registered, lit and fitted at once");
    c->add_option("project", cap->project, "project folder")->required();
    c->add_option("--view", cap->view, "view name or index the shots belong to")->required();
    c->add_option("--count", cap->count, "stop after this many shots (a RAW+JPEG pair is one; with --watch, files); "
                                         "default: until q, end of input or Ctrl-C");
    c->add_option("--camera", cap->camera, "the camera's key, serial, port or model (needed with several; `relume camera list`)");
    c->add_option("--watch", cap->watch, "take new photos from this folder instead of a camera (another program or a "
                                         "Wi-Fi card writes them); a file is taken once complete, each once, oldest first");
    c->add_flag("--auto", cap->autoShoot, "shoot --count shots one after another, without waiting for Enter");
    c->add_option("--render", cap->render, "write the relit view after each shot to this PNG");
    c->add_flag("--no-suggest", cap->noSuggest, "skip the coverage verdict and the next light (faster on large meshes)");
    c->add_flag("--json", cap->json, "one JSON object per line: connected, shot, file_failed, shot_failed, camera_lost, "
                                     "reconnected, skipped, recovered, done (docs/json.md)");
    c->footer("Each shot: downloaded into the project's incoming/ folder, its size checked against the camera's, fsynced\n"
              "and renamed, journalled as a photo, then lit from the sphere, projected, refitted and rendered.\n"
              "Shots made with the camera's own button are taken too. If the camera is unplugged the shot in\n"
              "flight is reported and capture resumes when it is plugged back. Files a crash left complete are\n"
              "registered at the next start; cut-off ones are removed (the camera's card keeps them).\n"
              "Examples:\n"
              "  relume capture vase.relume --view front\n"
              "  relume capture vase.relume --view front --count 24 --auto --json\n"
              "  relume capture vase.relume --view front --watch /media/card/DCIM/100NIKON");
    c->callback([cap, &g, &code] { code = runCommand([&] { return runCapture(*cap, g); }); });
}

}  // namespace relume::cli
