#pragma once
// Minimal leveled logging to a sink the application chooses (stderr in the CLI).
#include <functional>
#include <string>

namespace relume::log {

enum class Level { Debug, Info, Warning, Error };

using Sink = std::function<void(Level, const std::string&)>;

// Replaces the sink; the default writes warnings and errors to stderr.
void setSink(Sink sink);
void write(Level level, const std::string& message);

inline void info(const std::string& m) { write(Level::Info, m); }
inline void warning(const std::string& m) { write(Level::Warning, m); }

}  // namespace relume::log
