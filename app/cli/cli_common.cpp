#include "cli_common.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

namespace relume::cli {

namespace {
std::string& commandLine() {
    static std::string line = "relume";
    return line;
}
}  // namespace

void setCommandLine(int argc, char** argv) {
    std::string line = "relume";
    // The command and its first arguments: enough to recognise it, short enough for a message.
    for (int i = 1; i < argc && i < 4; ++i) line += std::string(" ") + argv[i];
    if (argc > 4) line += " …";
    commandLine() = line;
}

Expected<pipeline::Session> openSession(const std::string& folder, Access access, const GlobalOptions& options) {
    pipeline::OpenOptions o;
    o.write = access == Access::Write;
    o.command = commandLine();
    o.waitSeconds = options.waitSeconds;
    o.events = noticePrinter();
    return pipeline::Session::open(folder, o);
}

pipeline::EventHandler noticePrinter() {
    return [](const pipeline::Event& e) {
        const auto* n = std::get_if<pipeline::Notice>(&e);
        if (!n || n->severity == pipeline::Severity::Info) return;
        std::cerr << "relume: " << (n->severity == pipeline::Severity::Error ? "error: " : "warning: ") << n->text
                  << std::endl;
    };
}

std::atomic<bool>& cancelFlag() {
    static std::atomic<bool> flag{false};
    return flag;
}

Job makeJob(const GlobalOptions& options) {
    if (options.quiet || !::isatty(STDERR_FILENO)) return Job({}, &cancelFlag(), options.threads);
    struct State {
        std::chrono::steady_clock::time_point last{};
        std::string stage;
    };
    auto state = std::make_shared<State>();
    return Job(
        [state](double fraction, const std::string& stage) {
            const auto now = std::chrono::steady_clock::now();
            if (stage == state->stage && fraction < 1.0 && now - state->last < std::chrono::milliseconds(100))
                return;
            state->last = now;
            state->stage = stage;
            std::cerr << "\r\033[K" << stage << " " << static_cast<int>(std::round(fraction * 100)) << "%"
                      << (fraction >= 1.0 ? "\n" : "") << std::flush;
        },
        &cancelFlag(), options.threads);
}

Expected<model::ReflectanceModel> parseModelOption(const std::string& name) {
    auto m = model::parseModel(name);
    if (!m) return fail("--model: unknown model \"" + name + "\"; the models are " + model::modelNameList() +
                        " (see docs/method.md \"Reflectance models\")");
    return *m;
}

Expected<model::FitDomain> parseDomainOption(const std::string& name) {
    auto d = model::parseDomain(name);
    if (!d) return fail("--domain: unknown fit domain \"" + name + "\" (use linear or srgb)");
    return *d;
}

Expected<Eigen::Vector3d> parseVector3(const std::string& text, const std::string& option) {
    std::istringstream in(text);
    Eigen::Vector3d v;
    char comma1 = 0, comma2 = 0;
    if (!(in >> v.x() >> comma1 >> v.y() >> comma2 >> v.z()) || comma1 != ',' || comma2 != ',' ||
        !(in >> std::ws).eof())
        return fail(option + ": expected three numbers X,Y,Z, got \"" + text + "\"");
    if (!v.allFinite()) return fail(option + ": the values must be finite");
    return v;
}

std::string flagHint(const Error& e) {
    const std::string project = e.subject.file.empty() ? "PROJECT" : e.subject.file;
    const std::string view = e.subject.view.empty() ? "VIEW" : e.subject.view;
    switch (e.code) {
        case ErrorCode::GpuMemory: return "lower --gpu-memory-budget, or use --device cpu";
        case ErrorCode::GpuUnavailable: return "use --device cpu or auto";
        case ErrorCode::NotAligned:
            return "relume align " + project + " --view " + view + " --points PAIRS.json, or relume camera import";
        case ErrorCode::NoSphere: return "relume sphere --circle CX,CY,R or --rim X,Y ...";
        case ErrorCode::NoStartCamera: return "give --init CAMERA.json or --points PAIRS.json";
        case ErrorCode::TooFewReferences: return "--against geometry";
        case ErrorCode::NoFocal: return "give --focal PIXELS, or a camera";
        case ErrorCode::ChartNotFound: return "give the corners with --corners";
        case ErrorCode::AmbiguousCamera: return "choose one with --image NAME";
        case ErrorCode::NothingLeft: return "drop --exclude-used, or give other --candidates";
        default: return {};
    }
}

int reportError(const Error& e) {
    const std::string hint = flagHint(e);
    std::cerr << "relume: error: " << e.message << (hint.empty() ? "" : " (" + hint + ")") << std::endl;
    return 1;
}

void printJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

Expected<pipeline::ComputeDevice> openDevice(const GlobalOptions& options) {
    auto kind = pipeline::parseDeviceKind(options.device);
    if (!kind) return fail("--device: use auto, gpu or cpu");
    auto device = pipeline::selectDevice(*kind);
    if (!device) return failWithContext(device.error(), "--device " + options.device + ": ");
    if (device && !device->notice.empty() && !options.quiet && *kind == pipeline::DeviceKind::Auto &&
        !device->context && device->notice.find("software") == std::string::npos)
        std::cerr << "relume: note: " << device->notice << std::endl;
    return device;
}

Status useDevice(pipeline::Session& session, const pipeline::ComputeDevice& device, const GlobalOptions& options) {
    if (!device.context) return {};
    fit::GpuFitOptions gpu;
    gpu.memoryBudget = options.gpuMemoryBudgetMiB << 20;
    return session.useGpu(*device.context, gpu);
}

Expected<std::vector<int>> selectViews(const pipeline::Session& session, const std::string& view) {
    if (!view.empty()) {
        auto v = session.resolveView(view);
        if (!v) return std::unexpected(v.error());
        return std::vector<int>{*v};
    }
    std::vector<int> views;
    for (std::size_t v = 0; v < session.project().views.size(); ++v) views.push_back(static_cast<int>(v));
    if (views.empty()) return fail("the project has no view yet; add one with `relume add-view`");
    return views;
}

}  // namespace relume::cli
