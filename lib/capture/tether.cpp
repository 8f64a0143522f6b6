#include "capture/tether.h"

#include <algorithm>
#include <cctype>
#include <thread>

namespace relume::capture {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

bool containsWord(std::string text, const std::string& word) {
    std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
    return text.find(word) != std::string::npos;
}

int msSince(Clock::time_point t) {
    return static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - t).count());
}

}  // namespace

Tether::Tether(std::unique_ptr<Camera> camera, TetherOptions options)
    : m_camera(std::move(camera)), m_options(options) {}

Expected<std::string> Tether::prepare() {
    auto state = m_camera->state();
    if (!state) return std::unexpected(state.error());
    m_keepsOnCard = false;
    m_hasCard = state->hasCard;
    auto target = m_camera->setting("target");
    if (state->hasCard && target) {
        // Drivers default to the camera's RAM on some bodies (Nikon): a shot there is gone at the
        // next one unless downloaded, so the card is chosen explicitly.
        const auto card = std::find_if(target->choices.begin(), target->choices.end(),
                                       [](const std::string& c) { return containsWord(c, "card"); });
        if (card != target->choices.end()) {
            if (auto set = m_camera->setSetting("target", *card); !set) return std::unexpected(set.error());
            m_keepsOnCard = true;
            return "shots are kept on the camera's card as a backup (capture target \"" + *card + "\")";
        }
    }
    if (!state->hasCard)
        return std::string("the camera has no card: each shot is deleted from its buffer once its download is verified");
    return std::string("the camera offers no card target: shots it writes to its card stay there; shots it keeps in "
                       "its buffer are deleted from it once their download is verified, so that it never fills");
}

Status Tether::retryBusy(const std::function<Status()>& call) {
    int delay = m_options.busyFirstDelayMs;
    for (int attempt = 0;; ++attempt) {
        auto st = call();
        if (st || st.error().code != ErrorCode::CameraBusy || attempt >= m_options.busyRetries) return st;
        std::this_thread::sleep_for(std::chrono::milliseconds(delay));
        delay *= 2;
    }
}

bool Tether::keepOnCamera(const CameraFile& file) const {
    return m_keepsOnCard || (m_hasCard && file.folder.find("/DCIM") != std::string::npos);
}

FileOutcome Tether::fetch(const CameraFile& file, const fs::path& project, int view) {
    FileOutcome out{file, fail("not fetched"), false};
    Expected<StagedFile> staged = fail("not fetched");
    for (int attempt = 0; attempt < std::max(1, m_options.downloadAttempts); ++attempt) {
        (void)retryBusy([&]() -> Status {
            staged = downloadToProject(*m_camera, file, project, view);
            if (!staged) return std::unexpected(staged.error());
            return {};
        });
        // Lost camera or full disk: trying again now cannot help. A cut or short download can
        // (a file still being written, gphoto2#529), and in the camera's RAM it is the only copy.
        if (staged || staged.error().code == ErrorCode::CameraGone || staged.error().code == ErrorCode::DiskFull) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(m_options.busyFirstDelayMs * 2));
    }
    out.staged = std::move(staged);
    if (out.staged && !keepOnCamera(file)) {
        // Verified and durable in the project: the camera's copy may go, so its buffer never fills.
        out.deletedFromCamera = static_cast<bool>(retryBusy([&] { return m_camera->remove(file); }));
    }
    return out;
}

Status Tether::handOver(const CameraFile& file, const fs::path& project, int view,
                        const std::function<void(FileOutcome)>& onFile) {
    FileOutcome out = fetch(file, project, view);
    const bool gone = !out.staged && out.staged.error().code == ErrorCode::CameraGone;
    Error lost = gone ? out.staged.error() : Error{};
    onFile(std::move(out));
    if (gone) return std::unexpected(lost);
    return {};
}

Status Tether::collect(bool started, const fs::path& project, int view,
                       const std::function<void(FileOutcome)>& onFile, int maxWaitMs) {
    const auto begin = Clock::now();
    auto lastFile = Clock::now();
    bool anyFile = false, complete = false;
    for (;;) {
        int budget;
        if (anyFile) budget = (complete ? m_options.quietAfterCompleteMs : m_options.quietMs) - msSince(lastFile);
        else budget = (started ? m_options.firstFileTimeoutMs : maxWaitMs) - msSince(begin);
        if (budget <= 0) break;
        auto e = m_camera->waitEvent(std::min(budget, 200));
        if (!e) return std::unexpected(e.error());
        if (e->type == CameraEvent::Type::CaptureComplete) {
            complete = true;
            continue;
        }
        if (e->type != CameraEvent::Type::FileAdded) continue;
        lastFile = Clock::now();
        anyFile = true;
        if (!m_seen.insert(e->file.path()).second) continue;  // announced again
        if (auto st = handOver(e->file, project, view, onFile); !st) return st;
        lastFile = Clock::now();  // the download's time is not the camera's silence
    }
    if (started && !anyFile)
        return fail(ErrorCode::CameraGone, "the camera announced no file within " +
                                               std::to_string(m_options.firstFileTimeoutMs / 1000) +
                                               " s of the shot: check that it fired and that it is still connected");
    return {};
}

Status Tether::shoot(const fs::path& project, int view, const std::function<void(FileOutcome)>& onFile) {
    // Files announced before this shot (the shutter button) first, so the order stays the camera's.
    if (auto st = collect(false, project, view, onFile, 10); !st) return st;
    auto triggered = retryBusy([&] { return m_camera->trigger(); });
    if (!triggered && triggered.error().code == ErrorCode::NotSupported) {
        // Drivers without trigger: the blocking capture returns the first file; the rest (the
        // other half of RAW+JPEG) arrive as events.
        Expected<CameraFile> first = fail("not taken");
        triggered = retryBusy([&]() -> Status {
            first = m_camera->captureBlocking();
            if (!first) return std::unexpected(first.error());
            return {};
        });
        if (triggered && m_seen.insert(first->path()).second) {
            if (auto st = handOver(*first, project, view, onFile); !st) return st;
            return collect(false, project, view, onFile, m_options.quietMs);
        }
    }
    if (!triggered) return triggered;
    return collect(true, project, view, onFile, 0);
}

Status Tether::listen(int timeoutMs, const fs::path& project, int view, const std::function<void(FileOutcome)>& onFile) {
    return collect(false, project, view, onFile, timeoutMs);
}

}  // namespace relume::capture
