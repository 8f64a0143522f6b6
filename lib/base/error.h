#pragma once
// Errors from the outside world (files, devices, calibration) travel as values: Expected<T> holds
// either the result or an Error. Its message says what went wrong in words a user can act on and
// names no client's controls (no command-line flag, no menu): a client adds its own hint for the
// code ("use --device cpu" in the CLI, a button in the studio). The subject says which photo,
// view or file the error concerns, so that a client can point at it.
#include <expected>
#include <string>
#include <utility>

namespace relume {

enum class ErrorCode {
    Other,            // not classified further
    InvalidArgument,  // a value given is malformed or out of range
    NotFound,         // the photo, view or file named does not exist
    AlreadyExists,    // a project, view or file of that name exists
    Unreadable,       // a file cannot be read or decoded
    WriteFailed,      // a file cannot be written
    ReadOnly,         // the project was opened for reading
    Busy,             // another process changes the project
    NewerSchema,      // a file written by a newer Relume
    NotAligned,       // the view's pose is still a placeholder made from a photo
    NoSphere,         // no chrome sphere found: the outline must be given
    NoStartCamera,    // the alignment has no start that sees the object
    TooFewReferences, // the alignment's reference photos texture too little of the view
    NoFocal,          // the photo has no EXIF focal: the focal or a camera must be given
    ChartNotFound,    // the colour chart was not found: its corners must be given
    AmbiguousCamera,  // a camera file holds several cameras: one must be chosen by image name
    NothingLeft,      // every candidate was excluded
    GpuUnavailable,   // no GPU context could be made
    GpuMemory,        // the GPU cannot hold the work: a smaller budget (chunks) or the CPU
    NothingToUndo,    // the journal has no command to undo (or redo)
    UndoUnavailable,  // the command cannot be undone: its files were purged, or the project changed since
    NoCamera,         // no camera is connected (or none matches the one asked for)
    SeveralCameras,   // more than one camera is connected: one must be chosen
    CameraGone,       // the camera stopped answering: unplugged, switched off, or its cable failed
    CameraBusy,       // the camera is busy (focusing, writing to its card): try again shortly
    CameraHeld,       // another program (usually the desktop's file manager) holds the camera
    CardFull,         // the camera's card (or its buffer) is full
    DiskFull,         // the disk holding the project is full
    NotSupported,     // this camera or its driver cannot do it (live view, a setting, trigger)
};

// What an error concerns; empty fields concern nothing in particular.
struct ErrorSubject {
    int photo = -1;       // a photo id
    std::string view;     // a view's name
    std::string file;     // a path
};

struct Error {
    std::string message;
    ErrorCode code = ErrorCode::Other;
    ErrorSubject subject;
};

template <class T>
using Expected = std::expected<T, Error>;

// For functions that produce nothing but may fail.
using Status = Expected<void>;

inline std::unexpected<Error> fail(std::string message) {
    return std::unexpected<Error>(Error{std::move(message)});
}

inline std::unexpected<Error> fail(ErrorCode code, std::string message, ErrorSubject subject = {}) {
    return std::unexpected<Error>(Error{std::move(message), code, std::move(subject)});
}

// The same error with context before its message ("reading bunny.ply: "); code and subject kept.
inline std::unexpected<Error> failWithContext(const Error& e, const std::string& context) {
    return std::unexpected<Error>(Error{context + e.message, e.code, e.subject});
}

// Prefixes the error with context and passes a value through untouched.
template <class T>
Expected<T> withContext(Expected<T> result, const std::string& context) {
    if (!result) return failWithContext(result.error(), context);
    return result;
}

}  // namespace relume
