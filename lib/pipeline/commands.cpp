#include "pipeline/commands.h"

namespace relume::pipeline {

Status Command::outOfTurn(const std::string& why) const {
    std::string message = "\"";  // built step by step: GCC 12 warns wrongly on "x" + std::string&&
    message += text();
    message += "\" ";
    message += why;
    return fail(ErrorCode::UndoUnavailable, std::move(message));
}

Status Command::apply(Session& session, const Job& job) {
    const std::int64_t before = session.lastJournalSeq();
    if (auto st = doApply(session, job); !st) return st;
    m_seq = session.lastJournalSeq() == before ? 0 : session.lastJournalSeq();
    return {};
}

Status Command::undo(Session& session) {
    if (m_seq == 0) return {};  // it changed nothing
    if (session.nextUndo() != m_seq) return outOfTurn("is not the newest change in effect; undo the later ones first");
    auto e = session.undo();
    return e ? Status{} : Status(std::unexpected(e.error()));
}

Status Command::redo(Session& session) {
    if (m_seq == 0) return {};
    if (session.nextRedo() != m_seq) return outOfTurn("is not the newest change undone; redo the later ones first");
    auto e = session.redo();
    return e ? Status{} : Status(std::unexpected(e.error()));
}

std::string AddPhotos::text() const { return "Add " + std::to_string(files.size()) + " photo(s)"; }

Status AddPhotos::doApply(Session& s, const Job& job) {
    auto r = s.addPhotos(view, files, lights, role, job);
    if (!r) return std::unexpected(r.error());
    added = r->ids;
    return {};
}

std::string RemovePhotos::text() const { return "Remove photo" + std::string(photos.size() > 1 ? "s " : " ") + photoIdList(photos); }

std::string SetRole::text() const {
    return "Make photo" + std::string(photos.size() > 1 ? "s " : " ") + photoIdList(photos) + " " + model::roleName(role);
}

std::string SetLight::text() const {
    return (lightLp ? "Set the light of photo " : "Clear the light of photo ") + std::to_string(photo);
}

Status DetectLights::doApply(Session& s, const Job& job) {
    auto r = s.detectLights(view, all, job);
    return r ? Status{} : Status(std::unexpected(r.error()));
}

Status CalibrateColor::doApply(Session& s, const Job& job) {
    auto r = s.calibrateColor(view, request, job);
    return r ? Status{} : Status(std::unexpected(r.error()));
}

}  // namespace relume::pipeline
