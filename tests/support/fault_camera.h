#pragma once
// A camera that injects faults, beside the real libgphoto2 one (the virtual camera) and behind the
// same interface (capture/camera.h): each shot brings files held in memory, and a shot can fail
// the way real cameras do (a download cut half way, the camera unplugged mid-transfer, a 0-byte
// file, busy twice, a full card, a download that never ends).
#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "capture/camera.h"

namespace relume::test {

enum class Fault {
    None,
    DownloadFailsHalfway,  // half the bytes, then an I/O error; the camera stays
    VanishMidTransfer,     // half the bytes, then the camera is gone until replugged
    ZeroBytes,             // the camera announces the file with size 0
    BusyTwice,             // the trigger answers "busy" twice, then works
    CardFull,              // the trigger answers "card full"
    StallForever,          // half the bytes, then the download blocks (for kill -9 tests)
};

struct FakeFile {
    std::string name;
    std::vector<unsigned char> bytes;
};

struct FakeShot {
    std::vector<FakeFile> files;
    Fault fault = Fault::None;
};

// What the driver and its camera share: the script, and whether the camera is plugged in.
struct FakeRig {
    std::vector<FakeShot> shots;
    bool hasCard = true;
    bool hasTarget = true;
    bool supportsTrigger = true;
    int replugAfterDetects = 2;   // after a vanish, detect() finds nothing this many times
    std::vector<unsigned char> previewJpeg;  // live view frames; empty: no live view
    int triggerDelayMs = 0;       // how long the exposure takes before its files are announced
    bool held = false;            // another program holds the camera: open() fails
    std::function<void()> onStall;  // called once the stalled download has written its half
    std::function<void()> onDownload;  // called before each download writes (e.g. to fill the disk)

    std::mutex mutex;
    std::size_t nextShot = 0;
    bool plugged = true;
    int detectsWhileGone = 0;
    int busyLeft = 0;
    std::vector<std::string> deleted;    // files removed from the camera
    std::string target = "Internal RAM";
    std::vector<capture::CameraFile> pendingEvents;  // files the next waitEvent calls announce
    std::vector<FakeFile> buttonFiles;               // shots made with the camera's own button
    int previewFrames = 0;                           // live view frames served

    // The operator presses the camera's shutter button: a file nobody asked for is announced.
    void pressButton(FakeFile file);
};

// A driver that finds one fake camera (serial "FAKE1", port "usb:009,001") while it is plugged.
std::unique_ptr<capture::CameraDriver> fakeDriver(std::shared_ptr<FakeRig> rig);

// The bytes of a file on disk.
std::vector<unsigned char> fileBytes(const std::string& path);

}  // namespace relume::test
