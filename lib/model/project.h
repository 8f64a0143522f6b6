#pragma once
// The project of record: what the manifest (project.json) stores. Plain values; reading and
// writing live in io/project_file.h. A photo's light is kept as it was measured, in its view's
// camera frame (light.h); its world direction follows the view's current pose (worldLight).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "model/camera.h"
#include "model/color_correction.h"
#include "model/reflectance.h"
#include "model/sphere_outline.h"

namespace relume::model {

enum class PhotoRole { Fit, Control, Skipped };
// new: registered, not projected yet; projected: samples in the cache; failed: see message.
enum class PhotoStatus { New, Projected, Failed };
// Where a photo's light came from, and how sure it is. Only lights with status ok enter the fit:
// a doubtful sphere detection waits for the user (set the light by hand or re-detect).
enum class LightSource { None, Manual, LpFile, Sphere };
enum class LightStatus { Ok, Doubtful, Failed };

struct View {
    std::string name;
    Camera camera;
    std::vector<SphereOutline> spheres;  // chrome spheres in the frame; masked out of projections
    // Where the camera came from, for the user: "given", "imported (colmap)", "points (PnP)",
    // "mi refined" ... Free text, shown by `relume info`.
    std::string cameraSource = "given";
    std::optional<ColorCorrection> color;  // from a colour chart; absent: photos used as they are
};

// The words in a view's camera source while its pose is a placeholder (a camera made from a
// photo's size and EXIF, `relume add-view --from-photo`), until `relume align` places it.
inline constexpr std::string_view kPoseNotAligned = "pose not aligned";
inline bool poseAligned(const View& v) { return v.cameraSource.find(kPoseNotAligned) == std::string::npos; }

// A view's name is a name, never a path: it becomes a file name (cache/coverage/<view>.png). The
// reason a name cannot be one (empty, a number, a path separator, a control character, "." or
// "..", leading or trailing spaces, over 100 bytes), or nullopt when it is fine.
std::optional<std::string> viewNameProblem(std::string_view name);

struct Photo {
    int id = 0;                // stable, never reused within a project (unless its addition is undone)
    std::string file;          // relative to the project folder, e.g. "photos/0003_img.jpg"
    std::string originalName;  // base name as given by the user (matches .lp entries)
    // The file as imported, so that `relume check` can tell a whole photo from a damaged one:
    // its size and SHA-256 (lowercase hex). 0 and empty for photos imported before they were kept.
    std::uint64_t bytes = 0;
    std::string sha256;
    int view = 0;              // index into Project::views
    // The light in the view's camera frame, RTI convention (model/light.h: x right, y up, z towards
    // the camera), unit; absent until known. Kept in that frame because that is where the sphere,
    // `--light` and `.lp` measure it: when the view's pose changes (align, a camera import) the
    // world direction turns with the camera (worldLight).
    std::optional<Eigen::Vector3d> lightLp;
    // Sphere lights: the highlight found on each of the view's spheres (pixels; absent where that
    // sphere showed none), so that the direction can be computed again when the view's intrinsics
    // change (a focal from PnP or the MI refinement). Empty for other sources.
    std::vector<std::optional<Eigen::Vector2d>> highlights;
    LightSource lightSource = LightSource::None;
    LightStatus lightStatus = LightStatus::Ok;
    double lightConfidence = 1.0;  // 0..1 for sphere detections; 1 for given lights
    std::string lightMessage;      // why a detection failed or is doubtful
    PhotoRole role = PhotoRole::Fit;
    PhotoStatus status = PhotoStatus::New;
    std::string message;       // why it failed, or a calibration note
};

// The record of `fit --model auto` (pipeline/model_selection.h): every candidate's held-out
// figure on the fit photos (k-fold by photo; control photos never take part).
struct ModelScore {
    ReflectanceModel model = ReflectanceModel::CosCubic;
    FitDomain domain = FitDomain::Linear;
    double heldOutPsnrSrgb = 0;  // dB, over the held-out samples, sRGB-encoded values
};
struct ModelSelection {
    int folds = 0;
    std::size_t samples = 0;        // held-out samples scored per candidate
    std::vector<ModelScore> scores;  // best first; the first is the chosen model
};

// The z axis of the frame in which the basis models read the light (model/tangent_frame.h):
// each vertex's normal, or the first view's direction towards its camera for every vertex (an RTI
// relief: the frame RTI tools use, so that the relief's own slopes are what the basis models and
// lamps at low elevation never fall below a tilted vertex's horizon).
enum class BasisFrame { Normal, View };

// Sample propagation to neighbours (samples/propagation.h, METHOD.md): on by default.
struct PropagationSettings {
    bool enabled = true;
    double minCoverage = 0.5;       // vertices whose coverage ratio is below this receive samples
    double maxNormalAngleDeg = 30;  // to the neighbour that lends and to the sample's origin
    int maxIterations = 16;
};

struct Settings {
    ReflectanceModel model = ReflectanceModel::CosCubic;
    BasisFrame frame = BasisFrame::Normal;
    FitDomain domain = FitDomain::Linear;   // what the model predicts: linear RGB or sRGB values
    std::optional<ModelSelection> selection;  // present when the model was chosen automatically
    double saturation = 0.98;  // a sample is dropped when any linear channel is ≥ this
    double ambient = 0.0;      // rendered colour in shadow = ambient × polynomial part
    int depthMapSize = 2048;   // longest side of depth and shadow maps, pixels
    PropagationSettings propagation;
};

struct Project {
    // 2: lights in the view's frame ("light_lp"); 1 kept world lights ("light"), read in the
    // view's frame at its pose when opened.
    static constexpr int kSchemaVersion = 2;
    int schemaVersion = kSchemaVersion;
    std::string name;
    std::string meshFile;          // relative to the project folder, e.g. "mesh/bunny.ply"
    std::string meshOriginalName;
    std::vector<View> views;
    std::vector<Photo> photos;
    Settings settings;
    int nextPhotoId = 1;

    const Photo* findPhoto(int id) const;
};

const char* roleName(PhotoRole r);    // "fit" | "control" | "skipped"
const char* statusName(PhotoStatus s);  // "new" | "projected" | "failed"
std::optional<PhotoRole> parseRole(std::string_view s);
std::optional<PhotoStatus> parseStatus(std::string_view s);
const char* lightSourceName(LightSource s);  // "none" | "manual" | "lp" | "sphere"
const char* lightStatusName(LightStatus s);  // "ok" | "doubtful" | "failed"
std::optional<LightSource> parseLightSource(std::string_view s);
std::optional<LightStatus> parseLightStatus(std::string_view s);
// A light that may enter the fit: known, and not a doubtful or failed detection.
inline bool hasUsableLight(const Photo& p) { return p.lightLp && p.lightStatus == LightStatus::Ok; }
// The photo's light in the world frame (unit, towards the light) at its view's current pose.
std::optional<Eigen::Vector3d> worldLight(const Project& project, const Photo& photo);

}  // namespace relume::model
