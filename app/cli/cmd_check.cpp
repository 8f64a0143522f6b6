// `relume check PROJECT [--repair [--from FOLDER]] [--json]`: whether the project is whole
// (pipeline/project_check.h), and what could be put right without losing anything.
#include <iostream>

#include "cli_common.h"
#include "pipeline/project_check.h"

namespace relume::cli {
using nlohmann::json;

namespace {

struct CheckArgs {
    std::string project, from;
    bool repair = false, json = false;
};

const char* severityName(pipeline::CheckFinding::Severity s) {
    return s == pipeline::CheckFinding::Severity::Damage ? "damage" : "note";
}

json reportJson(const std::string& project, const pipeline::CheckReport& r) {
    json findings = json::array();
    for (const auto& f : r.findings)
        findings.push_back({{"severity", severityName(f.severity)},
                            {"area", f.area},
                            {"file", f.file},
                            {"photo", f.photo > 0 ? json(f.photo) : json(nullptr)},
                            {"problem", f.problem},
                            {"action", f.action},
                            {"repaired", f.repaired}});
    return {{"project", project},
            {"consistent", r.consistent()},
            {"repair", r.repair},
            {"remaining", r.remaining()},
            {"checked",
             {{"journal_entries", r.journalEntries},
              {"mesh_vertices", r.meshVertices},
              {"photos", r.photos},
              {"photos_verified", r.photosVerified},
              {"photos_unrecorded", r.photosUnrecorded},
              {"caches", r.caches}}},
            {"findings", findings}};
}

void printReport(const std::string& project, const pipeline::CheckReport& r) {
    std::cout << "checked " << project << ": journal (" << r.journalEntries << " entries), mesh (" << r.meshVertices
              << " vertices), " << r.photos << " photos (" << r.photosVerified << " verified against their SHA-256"
              << (r.photosUnrecorded ? ", " + std::to_string(r.photosUnrecorded) + " without one recorded" : "")
              << "), " << r.caches << " sample caches\n";
    for (const auto& f : r.findings) {
        std::cout << "  " << severityName(f.severity) << ": " << f.area;
        if (f.photo > 0 && f.area == "photo") std::cout << " " << f.photo;
        if (!f.file.empty()) std::cout << " " << f.file;
        std::cout << ": " << f.problem << "\n    " << (f.repaired ? "repaired: " : "") << f.action << "\n";
    }
    if (r.consistent())
        std::cout << "the project is consistent" << (r.findings.empty() ? "" : " (the notes above lose nothing)") << "\n";
}

Status runCheck(const CheckArgs& a, const GlobalOptions& g) {
    if (!a.from.empty() && !a.repair) return fail(ErrorCode::InvalidArgument, "--from restores files: give it with --repair");
    pipeline::CheckOptions options;
    options.repair = a.repair;
    if (!a.from.empty()) options.from = a.from;
    options.waitSeconds = g.waitSeconds;
    auto report = pipeline::checkProject(a.project, options, makeJob(g));
    if (!report) return std::unexpected(report.error());
    if (a.json) printJson(reportJson(a.project, *report));
    else printReport(a.project, *report);
    if (!report->consistent())
        return fail(std::to_string(report->remaining()) + " problem(s) remain in " + a.project +
                    (a.repair ? " (see above)" : " (see above; --repair puts right what it can)"));
    return {};
}

}  // namespace

void addCheckCommand(CLI::App& app, const GlobalOptions& g, ExitCode& code) {
    auto a = std::make_shared<CheckArgs>();
    auto* c = app.add_subcommand(
        "check", "verify a project: manifest, journal, mesh, every photo against the SHA-256 recorded at import,\n"
                 "the sample caches; --repair puts right what it can without losing anything");
    c->footer(
        "Exit status: 0 when the project is consistent (notes may remain: they lose nothing), 1 when damage\n"
        "remains (a photo missing or not the one imported, a mesh that does not load, an unreadable journal).\n"
        "--repair removes damaged or foreign sample caches (the next fit rebuilds them), records the SHA-256\n"
        "of photos imported before Relume kept it, and with --from FOLDER brings back missing or damaged\n"
        "files from copies there (a photo only when its bytes are those imported; a damaged one is kept under\n"
        "trash/damaged/). Examples:\n"
        "  relume check vase.relume\n"
        "  relume check vase.relume --repair --from /media/backup/vase-photos");
    c->add_option("project", a->project, "project folder")->required();
    c->add_flag("--repair", a->repair, "put right what can be (takes the project's lock)");
    c->add_option("--from", a->from, "with --repair: a folder (searched with its subfolders) holding copies of lost files");
    c->add_flag("--json", a->json, "machine-readable report: {consistent, remaining, checked, findings: [...]}");
    c->callback([a, &g, &code] { code = runCommand([&] { return runCheck(*a, g); }); });
}

}  // namespace relume::cli
