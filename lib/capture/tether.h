#pragma once
// One connected camera, driven as a tethering tool must (docs/capture.md): the capture target
// chosen so that no shot can be lost, a shot triggered and every file it brings collected until
// the camera is quiet (RAW+JPEG pairs, shots made with the camera's own button), each file
// downloaded into the project, verified, and deleted from the camera only when the camera keeps
// no card copy. Runs on the camera thread only (camera_thread.h).
#include <chrono>
#include <filesystem>
#include <functional>
#include <memory>
#include <set>
#include <string>

#include "capture/camera.h"
#include "capture/staging.h"

namespace relume::capture {

struct TetherOptions {
    int quietMs = 1500;            // no new file for this long: the shot has brought all its files
    int quietAfterCompleteMs = 400;  // the same once the camera said the capture is complete
    int firstFileTimeoutMs = 30000;  // the longest wait for a shot's first file (long exposures)
    int busyRetries = 6;           // "camera busy": retried after 100, 200, 400... ms
    int busyFirstDelayMs = 100;
    int downloadAttempts = 3;      // a download that fails (cut, 0 bytes, wrong size) is tried again
};

// What became of one file the camera announced.
struct FileOutcome {
    CameraFile file;
    Expected<StagedFile> staged;  // or why it was not kept
    bool deletedFromCamera = false;
};

class Tether {
public:
    explicit Tether(std::unique_ptr<Camera> camera, TetherOptions options = {});

    Camera& camera() { return *m_camera; }
    const CameraInfo& info() const { return m_camera->info(); }

    // The capture target: the card when the camera has one (it is the backup of every shot),
    // else the camera's buffer, emptied after each verified download. Returns what was chosen, in
    // words for the user.
    Expected<std::string> prepare();
    bool keepsOnCard() const { return m_keepsOnCard; }
    // Whether this file stays on the camera after its download: always with the card as the
    // target; with a card but no target setting, files in the card's DCIM folders stay and files
    // elsewhere (the camera's RAM, e.g. "/capt0000.jpg") go.
    bool keepOnCamera(const CameraFile& file) const;

    // Takes one shot and hands every file it brings (and any announced before it) to `onFile` as
    // soon as it is downloaded. Fails (CameraGone, CameraBusy after the retries, CardFull, ...) when
    // the shot could not be taken or the camera was lost; the files handed over until then stay.
    Status shoot(const std::filesystem::path& project, int view, const std::function<void(FileOutcome)>& onFile);
    // Files announced while idle (the camera's own shutter button), for up to `timeoutMs`.
    Status listen(int timeoutMs, const std::filesystem::path& project, int view,
                  const std::function<void(FileOutcome)>& onFile);

    // Runs `call` again while the camera answers "busy", with a doubling delay.
    Status retryBusy(const std::function<Status()>& call);

private:
    FileOutcome fetch(const CameraFile& file, const std::filesystem::path& project, int view);
    // Fetches the file and hands the outcome to the client; fails only when the camera went away.
    Status handOver(const CameraFile& file, const std::filesystem::path& project, int view,
                    const std::function<void(FileOutcome)>& onFile);
    // Collects files until the camera has been quiet; `started`: a shot is on its way.
    Status collect(bool started, const std::filesystem::path& project, int view,
                   const std::function<void(FileOutcome)>& onFile, int maxWaitMs);

    std::unique_ptr<Camera> m_camera;
    TetherOptions m_options;
    bool m_keepsOnCard = false;
    bool m_hasCard = false;
    std::set<std::string> m_seen;  // folder/name of every file handled: announced twice, fetched once
};

}  // namespace relume::capture
