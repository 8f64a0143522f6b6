#include "lab/rti_protocol.h"

#include <chrono>

#include "pipeline/model_selection.h"
#include "pipeline/rti_import.h"
#include "pipeline/validation.h"

namespace relume::lab {
using namespace relume::pipeline;
namespace fs = std::filesystem;

std::vector<int> rtiProtocolControlPositions() { return {2, 8, 14, 20, 26, 32, 38, 44}; }

Expected<RtiProtocolResult> runRtiProtocol(const fs::path& folder, const fs::path& rtiFolder,
                                           const std::vector<RtiCandidate>& candidates, bool withAuto,
                                           const Job& job) {
    std::error_code ec;
    fs::remove_all(folder, ec);
    RtiImportOptions o;
    o.controlAt = rtiProtocolControlPositions();
    auto imported = importRti(folder / (rtiFolder.filename().string() + ".relume"), rtiFolder, o, job);
    if (!imported) return std::unexpected(imported.error());
    Session& s = imported->session;
    RtiProtocolResult out;
    out.fitPhotos = imported->fitPhotos;
    out.controlPhotos = imported->controlPhotos;
    out.vertices = s.mesh().vertexCount();
    ValidationOptions vo;
    vo.allPixels = true;
    vo.pixelStep = 2;
    auto score = [&](RtiCandidateResult& r) -> Status {
        const auto start = std::chrono::steady_clock::now();
        auto fit = s.fit(job);
        if (!fit) return std::unexpected(fit.error());
        r.fitSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        r.model = fit->model;
        r.domain = fit->domain;
        r.fitted = fit->count(fit::VertexState::Fitted);
        r.underDetermined = fit->count(fit::VertexState::UnderDetermined);
        r.unobserved = fit->count(fit::VertexState::Unobserved);
        auto v = validate(s, *fit, {}, vo, job);
        if (!v) return std::unexpected(v.error());
        r.psnrSrgb = v->meanPsnrSrgb;
        return {};
    };
    for (const auto& c : candidates) {
        if (auto st = s.setModel(c.model, c.domain); !st) return std::unexpected(st.error());
        RtiCandidateResult r;
        if (auto st = score(r); !st) return std::unexpected(st.error());
        out.candidates.push_back(r);
    }
    if (withAuto) {
        auto chosen = selectModel(s, {}, job);
        if (!chosen) return std::unexpected(chosen.error());
        RtiCandidateResult r;
        r.automatic = true;
        if (auto st = score(r); !st) return std::unexpected(st.error());
        out.candidates.push_back(r);
    }
    return out;
}

}  // namespace relume::lab
