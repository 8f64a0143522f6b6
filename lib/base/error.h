#pragma once
// Errors from the outside world (files, devices, calibration) travel as values: Expected<T> holds
// either the result or an Error whose message a user can act on ("photo 12: ... — do this").
#include <expected>
#include <string>
#include <utility>

namespace relume {

struct Error {
    std::string message;
};

template <class T>
using Expected = std::expected<T, Error>;

// For functions that produce nothing but may fail.
using Status = Expected<void>;

inline std::unexpected<Error> fail(std::string message) {
    return std::unexpected<Error>(Error{std::move(message)});
}

// Prefixes the error with context ("reading bunny.ply: ") and passes a value through untouched.
template <class T>
Expected<T> withContext(Expected<T> result, const std::string& context) {
    if (!result) return fail(context + result.error().message);
    return result;
}

}  // namespace relume
