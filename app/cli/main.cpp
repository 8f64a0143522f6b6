// `relume`: the command-line client of the Relume pipeline. Each command is a thin layer over
// the same library API (pipeline::Session) that the studio uses.
#include <csignal>
#include <iostream>

#include "base/log.h"
#include "base/version.h"
#include "pipeline/compute_device.h"
#include "cli_common.h"

namespace {
void onInterrupt(int) { relume::cli::cancelFlag().store(true); }
}  // namespace

int main(int argc, char** argv) {
    using namespace relume;
    CLI::App app{
        "Relume: relightable per-vertex reflectance from photos of an object under a moving light.\n"
        "Typical session:\n"
        "  relume new vase.relume --mesh vase.ply\n"
        "  relume add-view vase.relume --camera front.json --name front\n"
        "  relume add-photo vase.relume --view front photos/*.jpg --lp lights.lp\n"
        "  relume add-photo vase.relume --view front control/*.jpg --lp lights.lp --control\n"
        "  relume fit vase.relume && relume validate vase.relume && relume export vase.relume --ply vase_model.ply\n"
        "Lights (--light, .lp) are in the view's camera frame: x right, y up, z towards the camera.",
        "relume"};
    app.require_subcommand(1);
    // The version, the commit it was built from, and where GPU-capable work would run here.
    app.set_version_flag("--version", [] {
        auto device = pipeline::selectDevice(pipeline::DeviceKind::Auto);
        std::string compute = device ? device->description : "CPU";
        if (device && !device->notice.empty()) compute += " (" + device->notice + ")";
        if (!device) compute += " (" + device.error().message + ")";
        return "relume " + version::describe() + "\ncompute: " + compute;
    }, "print the version, its commit and the compute device found, and exit");
    cli::GlobalOptions global;
    app.add_option("--threads", global.threads, "worker threads (0: one per core)")->check(CLI::NonNegativeNumber);
    app.add_flag("--quiet", global.quiet, "no progress on stderr");
    app.add_option("--device", global.device,
                   "where GPU-capable work runs: auto (default; a hardware GPU if there is one), gpu (any GL 4.3\n"
                   "context, software renderers included), cpu")
        ->check(CLI::IsMember({"auto", "gpu", "cpu"}));
    app.add_option("--gpu-memory-budget", global.gpuMemoryBudgetMiB,
                   "GPU memory a GPU stage (moments, fit) may hold at once, MiB (default: a quarter of what the\n"
                   "driver reports, else 512); larger meshes are processed in vertex chunks");
    app.add_option("--wait", global.waitSeconds,
                   "seconds to wait while another command changes the same project (default 5); then the\n"
                   "command refuses, naming the one that holds the project")
        ->check(CLI::NonNegativeNumber);
    app.fallthrough();
    cli::setCommandLine(argc, argv);

    cli::ExitCode code = 0;
    cli::addProjectCommands(app, global, code);
    cli::addHistoryCommands(app, global, code);
    cli::addCheckCommand(app, global, code);
    cli::addLightCommands(app, global, code);
    cli::addCameraCommands(app, global, code);
    cli::addAlignCommand(app, global, code);
    cli::addColorCommand(app, global, code);
    cli::addFitCommands(app, global, code);
    cli::addSuggestCommand(app, global, code);
    cli::addDemoCommand(app, global, code);
    cli::addBenchCommand(app, global, code);

    std::signal(SIGINT, onInterrupt);
    log::setSink([&](log::Level level, const std::string& message) {
        if (level >= log::Level::Warning) std::cerr << "relume: warning: " << message << std::endl;
    });
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::cerr << "relume: error: " << e.what() << " (see relume --help)" << std::endl;
        return 2;
    } catch (const Cancelled&) {
        std::cerr << "relume: cancelled; the project is as it was before this command" << std::endl;
        return 130;
    } catch (const std::exception& e) {
        std::cerr << "relume: internal error: " << e.what() << std::endl;
        return 3;
    }
    return code;
}
