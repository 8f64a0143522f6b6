#include "capture/gphoto_camera.h"

#include <gphoto2/gphoto2.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <map>
#include <cstdlib>
#include <thread>

namespace relume::capture {
namespace {

// The driver's widget names for each of Relume's setting keys, tried in order (they differ by
// vendor: Nikon's f-number is Canon's aperture).
const std::vector<std::string>& driverNames(const std::string& key) {
    static const std::map<std::string, std::vector<std::string>> names{
        {"iso", {"iso", "isospeed"}},
        {"shutter", {"shutterspeed", "shutterspeed2", "eosshutterspeed"}},
        {"aperture", {"f-number", "aperture"}},
        {"format", {"imagequality", "imageformat"}},
        {"whitebalance", {"whitebalance"}},
        {"target", {"capturetarget"}},
    };
    static const std::vector<std::string> none;
    auto it = names.find(key);
    return it == names.end() ? none : it->second;
}

// The last error text libgphoto2 gave through the context (it often says more than the code).
struct ContextMessages {
    std::string last;
};

void onContextError(GPContext*, const char* text, void* data) {
    if (text) static_cast<ContextMessages*>(data)->last = text;
}

Error gphotoError(int rc, const std::string& what, const ContextMessages* messages = nullptr) {
    std::string detail = gp_result_as_string(rc);
    if (messages && !messages->last.empty() && messages->last != detail) detail += ": " + messages->last;
    const std::string prefix = what + ": ";
    switch (rc) {
    case GP_ERROR_IO_USB_CLAIM:
    case GP_ERROR_IO_LOCK:
        return {prefix + "another program holds the camera, usually the desktop's file manager "
                         "(gvfs-gphoto2-volume-monitor) that mounted it. Release it: eject the camera in the "
                         "file manager, or run `gio mount -s gphoto2`, then connect again (" + detail + ")",
                ErrorCode::CameraHeld};
    case GP_ERROR_CAMERA_BUSY:
        return {prefix + "the camera is busy (focusing or writing to its card); try again (" + detail + ")",
                ErrorCode::CameraBusy};
    case GP_ERROR_NO_SPACE:
        return {prefix + "the camera's card is full: free space on it (copy the shots off and delete them) or "
                         "insert another card (" + detail + ")",
                ErrorCode::CardFull};
    case GP_ERROR_NOT_SUPPORTED:
        return {prefix + "this camera or its driver cannot do it (" + detail + ")", ErrorCode::NotSupported};
    case GP_ERROR_BAD_PARAMETERS:
        return {prefix + detail, ErrorCode::InvalidArgument};
    case GP_ERROR_MODEL_NOT_FOUND:
    case GP_ERROR_IO_USB_FIND:
    case GP_ERROR_IO:
    case GP_ERROR_IO_READ:
    case GP_ERROR_IO_WRITE:
    case GP_ERROR_IO_UPDATE:
    case GP_ERROR_IO_INIT:
    case GP_ERROR_TIMEOUT:
    case GP_ERROR_CAMERA_ERROR:
        return {prefix + "the camera stopped answering: check that it is on and its cable plugged in (" + detail + ")",
                ErrorCode::CameraGone};
    default:
        return {prefix + detail, ErrorCode::Other};
    }
}

std::unexpected<Error> failGp(int rc, const std::string& what, const ContextMessages* messages = nullptr) {
    return std::unexpected<Error>(gphotoError(rc, what, messages));
}

// Widget ownership: a single-config widget is a tree of its own, freed at its root.
struct WidgetFree {
    void operator()(CameraWidget* w) const {
        if (w) gp_widget_free(w);
    }
};
using WidgetPtr = std::unique_ptr<CameraWidget, WidgetFree>;

std::string widgetValueText(CameraWidget* w, CameraWidgetType type) {
    switch (type) {
    case GP_WIDGET_TEXT:
    case GP_WIDGET_RADIO:
    case GP_WIDGET_MENU: {
        const char* v = nullptr;
        if (gp_widget_get_value(w, &v) == GP_OK && v) return v;
        return "";
    }
    case GP_WIDGET_RANGE: {
        float v = 0;
        if (gp_widget_get_value(w, &v) == GP_OK) return std::to_string(v);
        return "";
    }
    case GP_WIDGET_TOGGLE: {
        int v = 0;
        if (gp_widget_get_value(w, &v) == GP_OK) return v ? "1" : "0";
        return "";
    }
    case GP_WIDGET_DATE: {
        int v = 0;
        if (gp_widget_get_value(w, &v) == GP_OK) return std::to_string(v);
        return "";
    }
    default:
        return "";
    }
}

class GphotoCamera final : public Camera {
public:
    GphotoCamera(CameraInfo info, GPContext* context, ::Camera* camera, std::unique_ptr<ContextMessages> messages)
        : m_info(std::move(info)), m_context(context), m_camera(camera), m_messages(std::move(messages)) {}

    ~GphotoCamera() override {
        if (m_inPreview) endPreview();
        if (m_lostContact)  // an exit right after an I/O failure can race the USB stack (libgphoto2#15)
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
        gp_camera_exit(m_camera, m_context);
        gp_camera_unref(m_camera);
        gp_context_unref(m_context);
    }

    const CameraInfo& info() const override { return m_info; }
    void setSerial(std::string serial) { m_info.serial = std::move(serial); }

    Expected<CameraSetting> setting(const std::string& key) override {
        auto w = findWidget(key);
        if (!w) return std::unexpected(w.error());
        return describe(key, w->first, w->second.get());
    }

    Status setSetting(const std::string& key, const std::string& value) override {
        auto found = findWidget(key);
        if (!found) return std::unexpected(found.error());
        auto& [name, widget] = *found;
        CameraSetting s = describe(key, name, widget.get());
        if (s.readOnly) return fail(ErrorCode::InvalidArgument, s.label + " is read-only on this camera");
        int rc = GP_OK;
        CameraWidgetType type;
        gp_widget_get_type(widget.get(), &type);
        switch (s.kind) {
        case CameraSetting::Kind::Choice: {
            if (std::find(s.choices.begin(), s.choices.end(), value) == s.choices.end()) {
                std::string list;
                for (const auto& c : s.choices) list += (list.empty() ? "" : ", ") + c;
                return fail(ErrorCode::InvalidArgument,
                            s.label + ": the camera does not take \"" + value + "\"; it takes: " + list);
            }
            rc = gp_widget_set_value(widget.get(), value.c_str());
            break;
        }
        case CameraSetting::Kind::Range: {
            char* end = nullptr;
            const float v = std::strtof(value.c_str(), &end);
            if (end == value.c_str() || *end || v < s.min || v > s.max)
                return fail(ErrorCode::InvalidArgument, s.label + ": give a number from " + std::to_string(s.min) +
                                                            " to " + std::to_string(s.max));
            rc = gp_widget_set_value(widget.get(), &v);
            break;
        }
        case CameraSetting::Kind::Toggle: {
            if (value != "0" && value != "1") return fail(ErrorCode::InvalidArgument, s.label + ": give 0 or 1");
            const int v = value == "1";
            rc = gp_widget_set_value(widget.get(), &v);
            break;
        }
        case CameraSetting::Kind::Text:
            rc = type == GP_WIDGET_DATE ? GP_ERROR_NOT_SUPPORTED : gp_widget_set_value(widget.get(), value.c_str());
            break;
        }
        if (rc != GP_OK) return failGp(rc, "setting " + s.label, m_messages.get());
        m_messages->last.clear();
        rc = gp_camera_set_single_config(m_camera, name.c_str(), widget.get(), m_context);
        if (rc != GP_OK) return failGp(rc, "setting " + s.label + " to \"" + value + "\"", m_messages.get());
        return {};
    }

    Expected<CameraState> state() override {
        CameraState st;
        if (auto w = findWidget("batterylevel")) st.battery = widgetValueText(w->second.get(), typeOf(w->second.get()));
        CameraStorageInformation* info = nullptr;
        int n = 0;
        const int rc = gp_camera_get_storageinfo(m_camera, &info, &n, m_context);
        if (rc == GP_OK) {
            for (int i = 0; i < n; ++i) {
                const auto& s = info[i];
                const bool writable = !(s.fields & GP_STORAGEINFO_ACCESS) || s.access == GP_STORAGEINFO_AC_READWRITE;
                if (!writable) continue;
                st.hasCard = true;
                if (s.fields & GP_STORAGEINFO_FREESPACEIMAGES)
                    st.shotsLeft = st.shotsLeft.value_or(0) + s.freeimages;
                if (s.fields & GP_STORAGEINFO_FREESPACEKBYTES)
                    st.freeBytes = st.freeBytes.value_or(0) + static_cast<std::uint64_t>(s.freekbytes) * 1024;
            }
            std::free(info);
        } else if (rc != GP_ERROR_NOT_SUPPORTED) {
            return failGp(rc, "reading the camera's storage", m_messages.get());
        }
        return st;
    }

    Status trigger() override {
        m_messages->last.clear();
        const int rc = gp_camera_trigger_capture(m_camera, m_context);
        if (rc != GP_OK) return lost(failGp(rc, "triggering the shot", m_messages.get()));
        return {};
    }

    Expected<CameraFile> captureBlocking() override {
        CameraFilePath path{};
        m_messages->last.clear();
        const int rc = gp_camera_capture(m_camera, GP_CAPTURE_IMAGE, &path, m_context);
        if (rc != GP_OK) return lost(failGp(rc, "taking the shot", m_messages.get()));
        return CameraFile{path.folder, path.name};
    }

    Expected<CameraEvent> waitEvent(int timeoutMs) override {
        CameraEventType type{};
        void* data = nullptr;
        const int rc = gp_camera_wait_for_event(m_camera, timeoutMs, &type, &data, m_context);
        if (rc == GP_ERROR_NOT_SUPPORTED) {  // drivers without events: an idle wait
            std::this_thread::sleep_for(std::chrono::milliseconds(timeoutMs));
            return CameraEvent{};
        }
        if (rc != GP_OK) {
            m_lostContact = true;
            return failGp(rc, "waiting for the camera", m_messages.get());
        }
        CameraEvent e;
        switch (type) {
        case GP_EVENT_FILE_ADDED: {
            const auto* p = static_cast<CameraFilePath*>(data);
            e.type = CameraEvent::Type::FileAdded;
            e.file = {p->folder, p->name};
            break;
        }
        case GP_EVENT_CAPTURE_COMPLETE:
            e.type = CameraEvent::Type::CaptureComplete;
            break;
        case GP_EVENT_TIMEOUT:
            e.type = CameraEvent::Type::Timeout;
            break;
        case GP_EVENT_UNKNOWN:
            e.type = CameraEvent::Type::Other;
            if (data) e.text = static_cast<const char*>(data);
            break;
        default:
            e.type = CameraEvent::Type::Other;
            break;
        }
        std::free(data);
        return e;
    }

    Expected<std::uint64_t> fileSize(const CameraFile& file) override {
        CameraFileInfo info{};
        const int rc = gp_camera_file_get_info(m_camera, file.folder.c_str(), file.name.c_str(), &info, m_context);
        if (rc != GP_OK) return lost(failGp(rc, "reading the size of " + file.path(), m_messages.get()));
        if (!(info.file.fields & GP_FILE_INFO_SIZE))
            return fail(ErrorCode::NotSupported, file.path() + ": the camera does not give the file's size");
        return static_cast<std::uint64_t>(info.file.size);
    }

    Status download(const CameraFile& file, int fd) override {
        // gp_file_free closes the descriptor it was given: it gets its own.
        const int own = ::dup(fd);
        if (own < 0) return fail(ErrorCode::WriteFailed, "cannot write the download (" + std::string(std::strerror(errno)) + ")");
        ::CameraFile* out = nullptr;
        if (int rc = gp_file_new_from_fd(&out, own); rc != GP_OK) {
            ::close(own);
            return failGp(rc, "downloading " + file.path());
        }
        m_messages->last.clear();
        const int rc = gp_camera_file_get(m_camera, file.folder.c_str(), file.name.c_str(), GP_FILE_TYPE_NORMAL, out,
                                          m_context);
        gp_file_free(out);
        if (rc != GP_OK) return lost(failGp(rc, "downloading " + file.path(), m_messages.get()));
        return {};
    }

    Status remove(const CameraFile& file) override {
        const int rc = gp_camera_file_delete(m_camera, file.folder.c_str(), file.name.c_str(), m_context);
        if (rc != GP_OK) return lost(failGp(rc, "deleting " + file.path() + " from the camera", m_messages.get()));
        return {};
    }

    Expected<std::vector<unsigned char>> preview() override {
        if (!m_inPreview) enterPreview();
        ::CameraFile* out = nullptr;
        gp_file_new(&out);
        const int rc = gp_camera_capture_preview(m_camera, out, m_context);
        std::vector<unsigned char> bytes;
        if (rc == GP_OK) {
            const char* data = nullptr;
            unsigned long size = 0;
            gp_file_get_data_and_size(out, &data, &size);
            bytes.assign(data, data + size);
        }
        gp_file_free(out);
        if (rc != GP_OK) return lost(failGp(rc, "live view", m_messages.get()));
        return bytes;
    }

    Status endPreview() override {
        if (!m_inPreview) return {};
        m_inPreview = false;
        return writeToggleTwice("viewfinder", 0);
    }

private:
    static CameraWidgetType typeOf(CameraWidget* w) {
        CameraWidgetType t{};
        gp_widget_get_type(w, &t);
        return t;
    }

    // The widget for a Relume key or a driver name, read alone.
    Expected<std::pair<std::string, WidgetPtr>> findWidget(const std::string& key) {
        std::vector<std::string> names = driverNames(key);
        if (names.empty()) names.push_back(key);
        int rc = GP_ERROR_BAD_PARAMETERS;
        for (const auto& n : names) {
            CameraWidget* w = nullptr;
            rc = gp_camera_get_single_config(m_camera, n.c_str(), &w, m_context);
            if (rc == GP_OK) return std::pair{n, WidgetPtr(w)};
            if (w) gp_widget_free(w);
            if (rc != GP_ERROR_BAD_PARAMETERS && rc != GP_ERROR_NOT_SUPPORTED) break;
        }
        if (rc == GP_ERROR_BAD_PARAMETERS || rc == GP_ERROR_NOT_SUPPORTED)
            return fail(ErrorCode::NotSupported, m_info.model + " has no setting \"" + key + "\"");
        return failGp(rc, "reading the setting " + key, m_messages.get());
    }

    static CameraSetting describe(const std::string& key, const std::string& name, CameraWidget* w) {
        CameraSetting s;
        s.key = key;
        s.name = name;
        const char* label = nullptr;
        gp_widget_get_label(w, &label);
        s.label = label ? label : name;
        int ro = 0;
        gp_widget_get_readonly(w, &ro);
        s.readOnly = ro != 0;
        const CameraWidgetType type = typeOf(w);
        s.value = widgetValueText(w, type);
        switch (type) {
        case GP_WIDGET_RADIO:
        case GP_WIDGET_MENU: {
            s.kind = CameraSetting::Kind::Choice;
            const int n = gp_widget_count_choices(w);
            for (int i = 0; i < n; ++i) {
                const char* c = nullptr;
                if (gp_widget_get_choice(w, i, &c) == GP_OK && c) s.choices.emplace_back(c);
            }
            break;
        }
        case GP_WIDGET_RANGE: {
            s.kind = CameraSetting::Kind::Range;
            float lo = 0, hi = 0, step = 0;
            gp_widget_get_range(w, &lo, &hi, &step);
            s.min = lo, s.max = hi, s.step = step;
            break;
        }
        case GP_WIDGET_TOGGLE:
            s.kind = CameraSetting::Kind::Toggle;
            break;
        default:
            s.kind = CameraSetting::Kind::Text;
            break;
        }
        return s;
    }

    // Drivers skip a write that equals the value they believe is set, which may not be the
    // camera's: the opposite value first, then the wanted one (Entangle's trick).
    Status writeToggleTwice(const std::string& name, int value) {
        for (int v : {1 - value, value}) {
            CameraWidget* w = nullptr;
            if (gp_camera_get_single_config(m_camera, name.c_str(), &w, m_context) != GP_OK) {
                if (w) gp_widget_free(w);
                return fail(ErrorCode::NotSupported, m_info.model + " has no live view switch");
            }
            WidgetPtr owned(w);
            gp_widget_set_value(w, &v);
            gp_camera_set_single_config(m_camera, name.c_str(), w, m_context);
        }
        return {};
    }

    void enterPreview() {
        m_inPreview = true;
        (void)writeToggleTwice("viewfinder", 1);  // cameras without the switch still may preview
    }

    // A failure that means the camera went away is remembered for the exit's sake.
    std::unexpected<Error> lost(std::unexpected<Error> failure) {
        if (failure.error().code == ErrorCode::CameraGone) m_lostContact = true;
        return failure;
    }

    CameraInfo m_info;
    GPContext* m_context;
    ::Camera* m_camera;
    std::unique_ptr<ContextMessages> m_messages;
    bool m_inPreview = false;
    bool m_lostContact = false;
};

class GphotoDriver final : public CameraDriver {
public:
    GphotoDriver() : m_context(gp_context_new()) {}
    ~GphotoDriver() override { gp_context_unref(m_context); }

    Expected<std::vector<CameraInfo>> detect() override {
        CameraList* list = nullptr;
        gp_list_new(&list);
        const int rc = gp_camera_autodetect(list, m_context);
        std::vector<CameraInfo> found;
        if (rc >= GP_OK) {
            for (int i = 0; i < gp_list_count(list); ++i) {
                const char* model = nullptr;
                const char* port = nullptr;
                gp_list_get_name(list, i, &model);
                gp_list_get_value(list, i, &port);
                if (!model || !port || std::string(port) == "usb:") continue;  // the bare entry is no camera
                found.push_back({model, port, ""});
            }
        }
        gp_list_free(list);
        if (rc < GP_OK) return failGp(rc, "looking for cameras");
        // The serial needs a connection; a camera held by another program keeps an empty one.
        for (auto& c : found)
            if (auto cam = openCamera(c)) c.serial = (*cam)->info().serial;
        return found;
    }

    Expected<std::unique_ptr<Camera>> open(const CameraInfo& camera) override {
        auto cam = openCamera(camera);
        if (!cam) return std::unexpected(cam.error());
        if (!camera.serial.empty() && (*cam)->info().serial != camera.serial)
            return fail(ErrorCode::NoCamera, "the camera on " + camera.port + " is not " + camera.key() +
                                                 " (its serial is " + (*cam)->info().serial + ")");
        return std::unique_ptr<Camera>(std::move(*cam));
    }

private:
    Expected<std::unique_ptr<GphotoCamera>> openCamera(const CameraInfo& c) {
        auto messages = std::make_unique<ContextMessages>();
        GPContext* context = gp_context_new();
        gp_context_set_error_func(context, onContextError, messages.get());
        ::Camera* camera = nullptr;
        gp_camera_new(&camera);
        const auto cleanup = [&] {
            gp_camera_unref(camera);
            gp_context_unref(context);
        };
        int rc = setModelAndPort(camera, c);
        if (rc == GP_OK) rc = gp_camera_init(camera, context);
        if (rc != GP_OK) {
            Error e = gphotoError(rc, "connecting to " + c.model + " on " + c.port, messages.get());
            cleanup();
            return std::unexpected(e);
        }
        auto out = std::make_unique<GphotoCamera>(CameraInfo{c.model, c.port, ""}, context, camera, std::move(messages));
        if (auto serial = out->setting("serialnumber")) out->setSerial(serial->value);
        return out;
    }

    static int setModelAndPort(::Camera* camera, const CameraInfo& c) {
        CameraAbilitiesList* abilities = nullptr;
        gp_abilities_list_new(&abilities);
        int rc = gp_abilities_list_load(abilities, nullptr);
        int index = rc >= GP_OK ? gp_abilities_list_lookup_model(abilities, c.model.c_str()) : rc;
        if (index >= GP_OK) {
            CameraAbilities a;
            gp_abilities_list_get_abilities(abilities, index, &a);
            rc = gp_camera_set_abilities(camera, a);
        } else {
            rc = index;
        }
        gp_abilities_list_free(abilities);
        if (rc < GP_OK) return rc;
        GPPortInfoList* ports = nullptr;
        gp_port_info_list_new(&ports);
        rc = gp_port_info_list_load(ports);
        index = rc >= GP_OK ? gp_port_info_list_lookup_path(ports, c.port.c_str()) : rc;
        if (index >= GP_OK) {
            GPPortInfo info;
            gp_port_info_list_get_info(ports, index, &info);
            rc = gp_camera_set_port_info(camera, info);
        } else {
            rc = index;
        }
        gp_port_info_list_free(ports);
        return rc < GP_OK ? rc : GP_OK;
    }

    GPContext* m_context;
};

}  // namespace

std::unique_ptr<CameraDriver> gphotoDriver() { return std::make_unique<GphotoDriver>(); }

}  // namespace relume::capture
