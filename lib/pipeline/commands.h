#pragma once
// The user's edits as command objects, shared by the CLI and a GUI's undo stack (a QUndoCommand
// holds one): apply() makes the change through the Session's one commit path (one journal entry),
// undo() takes it back and redo() reapplies it, both exactly (session.h "Changes"). A command is
// undone or redone only while it is the newest in effect (or the newest undone): a stack, as the
// journal is; otherwise it refuses and nothing changes.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"
#include "base/job.h"
#include "model/camera.h"
#include "model/project.h"
#include "model/sphere_outline.h"
#include "pipeline/session.h"

namespace relume::pipeline {

class Command {
public:
    virtual ~Command() = default;
    // What it does, for an undo menu ("Remove photos 3, 4").
    virtual std::string text() const = 0;
    // Applies it; on success it is the session's newest journal entry (journalSeq()). A command
    // that changes nothing (a role the photos have already) succeeds without an entry.
    Status apply(Session& session, const Job& job = Job::quiet());
    Status undo(Session& session);
    Status redo(Session& session);
    // Its journal entry; 0 before apply() or when it changed nothing.
    std::int64_t journalSeq() const { return m_seq; }

protected:
    virtual Status doApply(Session& session, const Job& job) = 0;

private:
    Status outOfTurn(const std::string& why) const;
    std::int64_t m_seq = 0;
};

struct AddPhotos final : Command {
    int view = 0;
    std::vector<std::filesystem::path> files;
    LightSource lights;
    model::PhotoRole role = model::PhotoRole::Fit;
    std::vector<int> added;  // the ids given, once applied
    std::string text() const override;
    Status doApply(Session& s, const Job& job) override;
};
struct RemovePhotos final : Command {
    std::vector<int> photos;
    std::string text() const override;
    Status doApply(Session& s, const Job&) override { return s.removePhotos(photos); }
};
struct SetRole final : Command {
    std::vector<int> photos;
    model::PhotoRole role = model::PhotoRole::Fit;
    std::string text() const override;
    Status doApply(Session& s, const Job&) override { return s.setRole(photos, role); }
};
struct RemoveView final : Command {
    int view = 0;
    std::string text() const override { return "Remove view " + std::to_string(view); }
    Status doApply(Session& s, const Job&) override { return s.removeView(view); }
};
struct SetLight final : Command {
    int photo = 0;
    std::optional<Eigen::Vector3d> lightLp;  // the view's frame; absent: clear the light
    std::string text() const override;
    Status doApply(Session& s, const Job&) override { return lightLp ? s.setLight(photo, *lightLp) : s.clearLight(photo); }
};
struct DetectLights final : Command {
    int view = 0;
    bool all = false;
    std::string text() const override { return "Detect the lights of view " + std::to_string(view); }
    Status doApply(Session& s, const Job& job) override;
};
struct SetSpheres final : Command {
    int view = 0;
    std::vector<model::SphereOutline> spheres;
    std::string text() const override { return "Set the sphere outlines of view " + std::to_string(view); }
    Status doApply(Session& s, const Job&) override { return s.setSpheres(view, spheres); }
};
// Accepting an aligned (or imported) camera.
struct SetCamera final : Command {
    int view = 0;
    model::Camera camera;
    std::string source = "given";
    std::string text() const override { return "Set the camera of view " + std::to_string(view); }
    Status doApply(Session& s, const Job&) override { return s.setCamera(view, camera, source); }
};
struct CalibrateColor final : Command {
    int view = 0;
    ViewColorRequest request;
    std::string text() const override { return "Calibrate the colours of view " + std::to_string(view); }
    Status doApply(Session& s, const Job& job) override;
};
struct ClearColor final : Command {
    int view = 0;
    std::string text() const override { return "Clear the colour correction of view " + std::to_string(view); }
    Status doApply(Session& s, const Job&) override { return s.clearColor(view); }
};

}  // namespace relume::pipeline
