#pragma once
// Shared plumbing of the `relume` commands: the run context (progress on stderr, Ctrl-C
// cancellation, thread count, --json), argument parsing helpers and error reporting.
#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <atomic>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "base/error.h"
#include "base/job.h"
#include "pipeline/compute_device.h"
#include "model/reflectance.h"
#include "pipeline/session.h"

namespace relume::cli {

struct GlobalOptions {
    int threads = 0;
    bool quiet = false;
    std::string device = "auto";     // --device auto|gpu|cpu
    std::size_t gpuMemoryBudgetMiB = 0;  // --gpu-memory-budget; 0: from the driver
    double waitSeconds = 5;              // --wait: for another command that writes the project
};

// The command line, as the project's lock names its holder (set once by main).
void setCommandLine(int argc, char** argv);

// Commands that change the project open it for writing: they hold its lock while they run.
// Commands that only read it (info, render, validate, export, coverage, suggest) take no lock.
enum class Access { Read, Write };
Expected<pipeline::Session> openSession(const std::string& folder, Access access, const GlobalOptions& options);
// The session's warnings and errors (pipeline::Notice) on stderr, as "relume: warning: ...".
pipeline::EventHandler noticePrinter();

// Set by the SIGINT handler; every Job made by makeJob() watches it.
std::atomic<bool>& cancelFlag();

// Progress on stderr when it is a terminal (throttled to ~10 Hz), nothing otherwise.
Job makeJob(const GlobalOptions& options);

// "X,Y,Z" → vector; fails with a message naming the option.
Expected<Eigen::Vector3d> parseVector3(const std::string& text, const std::string& option);
// --model and --domain values, with errors that list what is accepted.
Expected<model::ReflectanceModel> parseModelOption(const std::string& name);
Expected<model::FitDomain> parseDomainOption(const std::string& name);

// The compute device of --device; prints the one-line notice of an auto fallback on stderr.
Expected<pipeline::ComputeDevice> openDevice(const GlobalOptions& options);
// openDevice, then the session's fit on it when it is a GPU (the device must outlive the session).
Status useDevice(pipeline::Session& session, const pipeline::ComputeDevice& device, const GlobalOptions& options);

// The view named by --view, or every view of the project when none is named.
Expected<std::vector<int>> selectViews(const pipeline::Session& session, const std::string& view);

// The command-line way out of an error of this code ("lower --gpu-memory-budget, or use --device
// cpu"); empty when there is none. The library's messages name no flag: this is where they come in.
std::string flagHint(const Error& e);
// Prints "relume: error: <message> (<flag hint>)" on stderr and returns exit code 1.
int reportError(const Error& e);

void printJson(const nlohmann::json& j);

// The data folder (meshes, real captures) of `relume demo` and `relume bench` that holds `needed`
// (a path relative to it): $RELUME_DATA, else <prefix>/share/relume/data beside the binary; fails
// naming every place it looked and how to give it.
Expected<std::filesystem::path> dataFolder(const std::string& needed);

// Every command registers itself on the app with a callback that sets the exit code.
using ExitCode = int;
void addProjectCommands(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addFitCommands(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addHistoryCommands(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addLightCommands(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addCameraCommands(CLI::App& app, const GlobalOptions& global, ExitCode& code);
// `camera list`, `camera config` (on the camera command) and `capture` (on the app).
void addTetherCommands(CLI::App& camera, CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addAlignCommand(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addColorCommand(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addSuggestCommand(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addDemoCommand(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addBenchCommand(CLI::App& app, const GlobalOptions& global, ExitCode& code);
void addCheckCommand(CLI::App& app, const GlobalOptions& global, ExitCode& code);

// Runs a command body: returns its exit code, or 1 after reporting an error.
template <class Body>
ExitCode runCommand(Body&& body) {
    Status st = body();
    return st ? 0 : reportError(st.error());
}

}  // namespace relume::cli
