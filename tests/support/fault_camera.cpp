#include "support/fault_camera.h"

#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <thread>

namespace relume::test {
namespace {

using capture::CameraEvent;
using capture::CameraFile;

constexpr const char* kFolder = "/store_00010001/DCIM/100FAKE";

std::unexpected<Error> gone() {
    return fail(ErrorCode::CameraGone, "the camera stopped answering: check that it is on and its cable plugged in (I/O error)");
}

class FakeCamera final : public capture::Camera {
public:
    explicit FakeCamera(std::shared_ptr<FakeRig> rig) : m_rig(std::move(rig)) {}

    const capture::CameraInfo& info() const override { return m_info; }

    Expected<capture::CameraSetting> setting(const std::string& key) override {
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        if (key == "target" && m_rig->hasTarget)
            return capture::CameraSetting{"target", "capturetarget", "Capture Target", capture::CameraSetting::Kind::Choice,
                                          m_rig->target, {"Internal RAM", "Memory card"}};
        if (key == "iso")
            return capture::CameraSetting{"iso", "iso", "ISO Speed", capture::CameraSetting::Kind::Choice, m_iso,
                                          {"100", "200", "400"}};
        return fail(ErrorCode::NotSupported, "Fake camera has no setting \"" + key + "\"");
    }

    Status setSetting(const std::string& key, const std::string& value) override {
        auto s = setting(key);
        if (!s) return std::unexpected(s.error());
        if (std::find(s->choices.begin(), s->choices.end(), value) == s->choices.end())
            return fail(ErrorCode::InvalidArgument, s->label + ": the camera does not take \"" + value + "\"");
        std::lock_guard lock(m_rig->mutex);
        (key == "target" ? m_rig->target : m_iso) = value;
        return {};
    }

    Expected<capture::CameraState> state() override {
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        capture::CameraState st;
        st.battery = "80%";
        st.hasCard = m_rig->hasCard;
        if (m_rig->hasCard) st.shotsLeft = 500;
        return st;
    }

    Status trigger() override {
        if (m_rig->triggerDelayMs > 0) std::this_thread::sleep_for(std::chrono::milliseconds(m_rig->triggerDelayMs));
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        if (!m_rig->supportsTrigger) return fail(ErrorCode::NotSupported, "trigger: not supported");
        return fire();
    }

    Expected<CameraFile> captureBlocking() override {
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        if (auto st = fire(); !st) return std::unexpected(st.error());
        if (m_rig->pendingEvents.empty()) return fail("no file");
        CameraFile first = m_rig->pendingEvents.front();
        m_rig->pendingEvents.erase(m_rig->pendingEvents.begin());
        return first;
    }

    Expected<CameraEvent> waitEvent(int timeoutMs) override {
        {
            std::lock_guard lock(m_rig->mutex);
            if (!m_rig->plugged) return gone();
            if (!m_rig->pendingEvents.empty()) {
                CameraEvent e{CameraEvent::Type::FileAdded, m_rig->pendingEvents.front(), ""};
                m_rig->pendingEvents.erase(m_rig->pendingEvents.begin());
                return e;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(std::min(timeoutMs, 20)));
        return CameraEvent{};
    }

    Expected<std::uint64_t> fileSize(const CameraFile& file) override {
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        const auto* f = find(file);
        if (!f) return fail(ErrorCode::NotFound, file.path() + ": no such file");
        return f->second == Fault::ZeroBytes ? 0 : f->first->bytes.size();
    }

    Status download(const CameraFile& file, int fd) override {
        std::unique_lock lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        const auto* f = find(file);
        if (!f) return fail(ErrorCode::NotFound, file.path() + ": no such file");
        const auto& bytes = f->first->bytes;
        const Fault fault = f->second;
        const bool cut = fault == Fault::DownloadFailsHalfway || fault == Fault::VanishMidTransfer ||
                         fault == Fault::StallForever;
        const std::size_t n = cut ? bytes.size() / 2 : bytes.size();
        if (m_rig->onDownload) m_rig->onDownload();
        if (::write(fd, bytes.data(), n) != static_cast<ssize_t>(n)) return fail(ErrorCode::WriteFailed, "write failed");
        if (fault == Fault::DownloadFailsHalfway) return fail("downloading " + file.path() + ": Unspecified error (I/O in progress)");
        if (fault == Fault::VanishMidTransfer) {
            m_rig->plugged = false;
            m_rig->detectsWhileGone = 0;
            return gone();
        }
        if (fault == Fault::StallForever) {
            ::fsync(fd);
            auto onStall = m_rig->onStall;
            lock.unlock();
            if (onStall) onStall();
            for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
        }
        return {};
    }

    Status remove(const CameraFile& file) override {
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        m_rig->deleted.push_back(file.name);
        return {};
    }

    Expected<std::vector<unsigned char>> preview() override {
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged) return gone();
        if (m_rig->previewJpeg.empty()) return fail(ErrorCode::NotSupported, "live view: this camera has none");
        ++m_rig->previewFrames;
        return m_rig->previewJpeg;
    }
    Status endPreview() override { return {}; }

private:
    // The trigger's effect: the next scripted shot's files announced (or its fault returned).
    Status fire() {
        if (m_rig->nextShot >= m_rig->shots.size()) return fail("the fake camera has no more shots scripted");
        FakeShot& shot = m_rig->shots[m_rig->nextShot];
        if (shot.fault == Fault::BusyTwice && m_busyShot != m_rig->nextShot) {
            m_busyShot = m_rig->nextShot;
            m_rig->busyLeft = 2;
        }
        if (m_rig->busyLeft > 0) {
            --m_rig->busyLeft;
            return fail(ErrorCode::CameraBusy, "the camera is busy (focusing or writing to its card); try again");
        }
        if (shot.fault == Fault::CardFull) {
            ++m_rig->nextShot;
            return fail(ErrorCode::CardFull, "the camera's card is full: free space on it or insert another card");
        }
        for (const auto& f : shot.files) m_rig->pendingEvents.push_back({kFolder, f.name});
        m_fired.push_back(m_rig->nextShot++);
        return {};
    }

    const std::pair<const FakeFile*, Fault>* find(const CameraFile& file) {
        for (const auto& f : m_rig->buttonFiles)
            if (f.name == file.name) {
                m_found = {&f, Fault::None};
                return &m_found;
            }
        for (std::size_t s : m_fired)
            for (const auto& f : m_rig->shots[s].files)
                if (f.name == file.name) {
                    m_found = {&f, m_rig->shots[s].fault};
                    return &m_found;
                }
        return nullptr;
    }

    std::shared_ptr<FakeRig> m_rig;
    capture::CameraInfo m_info{"Fake Camera", "usb:009,001", "FAKE1"};
    std::string m_iso = "100";
    std::vector<std::size_t> m_fired;
    std::size_t m_busyShot = SIZE_MAX;
    std::pair<const FakeFile*, Fault> m_found;
};

class FakeDriver final : public capture::CameraDriver {
public:
    explicit FakeDriver(std::shared_ptr<FakeRig> rig) : m_rig(std::move(rig)) {}

    Expected<std::vector<capture::CameraInfo>> detect() override {
        std::lock_guard lock(m_rig->mutex);
        if (!m_rig->plugged && ++m_rig->detectsWhileGone > m_rig->replugAfterDetects) m_rig->plugged = true;
        if (!m_rig->plugged) return std::vector<capture::CameraInfo>{};
        return std::vector<capture::CameraInfo>{{"Fake Camera", "usb:009,001", "FAKE1"}};
    }

    Expected<std::unique_ptr<capture::Camera>> open(const capture::CameraInfo& c) override {
        if (m_rig->held)
            return fail(ErrorCode::CameraHeld, "connecting to " + c.model + ": another program holds the camera, usually "
                                               "the desktop's file manager");
        return std::unique_ptr<capture::Camera>(std::make_unique<FakeCamera>(m_rig));
    }

private:
    std::shared_ptr<FakeRig> m_rig;
};

}  // namespace

std::unique_ptr<capture::CameraDriver> fakeDriver(std::shared_ptr<FakeRig> rig) {
    return std::make_unique<FakeDriver>(std::move(rig));
}

void FakeRig::pressButton(FakeFile file) {
    std::lock_guard lock(mutex);
    pendingEvents.push_back({kFolder, file.name});
    buttonFiles.push_back(std::move(file));
}

std::vector<unsigned char> fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace relume::test
