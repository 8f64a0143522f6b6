#pragma once
// A tethered camera, as the capture needs it: the seam between Relume and a camera driver.
// The real one is libgphoto2 (gphoto_camera.h); a test camera that injects faults stands beside it
// behind the same interface. Every call blocks and must come from one thread only, the camera
// thread (camera_thread.h): cameras serve one caller at a time.
//
// Errors carry the codes of base/error.h: CameraGone (stopped answering), CameraBusy (try again),
// CameraHeld (another program holds it), CardFull, NotSupported, InvalidArgument (a value refused).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "base/error.h"

namespace relume::capture {

// One connected camera. A camera is known by its port and its serial number together: after a
// re-plug its port may change and two cameras of one model differ only by serial.
struct CameraInfo {
    std::string model;   // "Nikon DSC D750"
    std::string port;    // "usb:001,004"
    std::string serial;  // empty where the camera does not report one
    // "serial@port", or the port alone without a serial; what --camera and the studio remember.
    std::string key() const;
    // Whether `other` is this camera, perhaps on another port after a re-plug.
    bool sameCamera(const CameraInfo& other) const;
};

// A file on the camera: its folder and name, as the camera announces them.
struct CameraFile {
    std::string folder;  // "/store_00010001/DCIM/100NIKON"
    std::string name;    // "DSC_0001.NEF"
    std::string path() const { return folder + (folder.ends_with('/') ? "" : "/") + name; }
    bool operator==(const CameraFile&) const = default;
};

struct CameraEvent {
    enum class Type { Timeout, FileAdded, CaptureComplete, Other };
    Type type = Type::Timeout;
    CameraFile file;     // FileAdded
    std::string text;    // Other: the driver's description
};

// One setting as the camera describes it now (its choices may change, e.g. with the lens).
struct CameraSetting {
    enum class Kind { Choice, Text, Range, Toggle };
    std::string key;      // Relume's name: iso, shutter, aperture, format, whitebalance, target
    std::string name;     // the driver's name ("shutterspeed")
    std::string label;    // the camera's own label ("Shutter Speed")
    Kind kind = Kind::Text;
    std::string value;
    std::vector<std::string> choices;      // Choice
    double min = 0, max = 0, step = 0;      // Range
    bool readOnly = false;
};

// What the camera reports about itself, where it does.
struct CameraState {
    std::optional<std::string> battery;         // "75%"
    std::optional<std::int64_t> shotsLeft;       // free images on the card
    std::optional<std::uint64_t> freeBytes;      // free space on the card
    bool hasCard = false;                        // a writable storage (card) is present
};

class Camera {
public:
    virtual ~Camera() = default;
    virtual const CameraInfo& info() const = 0;

    // Settings, read and written one at a time (never the whole configuration per change).
    // `key` is one of settingKeys() or a driver name. A value the camera refuses fails with
    // InvalidArgument, naming the choices it takes.
    virtual Expected<CameraSetting> setting(const std::string& key) = 0;
    virtual Status setSetting(const std::string& key, const std::string& value) = 0;
    virtual Expected<CameraState> state() = 0;

    // Starts an exposure and returns at once; its files are announced by events. NotSupported
    // where the driver cannot (then captureBlocking).
    virtual Status trigger() = 0;
    // Exposes and returns the first file; later files of the same shot (RAW+JPEG) come as events.
    virtual Expected<CameraFile> captureBlocking() = 0;
    // The next event, or Timeout after `timeoutMs`. Any failure means the camera may be gone.
    virtual Expected<CameraEvent> waitEvent(int timeoutMs) = 0;

    // Size the camera gives for a file (checked against what a download wrote).
    virtual Expected<std::uint64_t> fileSize(const CameraFile& file) = 0;
    // Streams the file into the open file descriptor `fd` (written from its current offset).
    virtual Status download(const CameraFile& file, int fd) = 0;
    virtual Status remove(const CameraFile& file) = 0;

    // Live view: one preview frame (JPEG bytes). NotSupported without live view.
    virtual Expected<std::vector<unsigned char>> preview() = 0;
    // Leaves live view (lowers the mirror); a no-op where it was never entered.
    virtual Status endPreview() = 0;
};

// Finds and opens cameras.
class CameraDriver {
public:
    virtual ~CameraDriver() = default;
    virtual Expected<std::vector<CameraInfo>> detect() = 0;
    virtual Expected<std::unique_ptr<Camera>> open(const CameraInfo& camera) = 0;
};

// The settings a heritage operator sets, by Relume's names, in the order shown.
const std::vector<std::string>& operatorSettingKeys();

// The one camera to use among those detected: the one `wanted` names (a key, a serial, a port or
// a model), or the only one. NoCamera without any, SeveralCameras (listing them) when it is unclear.
Expected<CameraInfo> chooseCamera(const std::vector<CameraInfo>& found, const std::string& wanted);

}  // namespace relume::capture
