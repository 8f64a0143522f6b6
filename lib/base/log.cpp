#include "base/log.h"

#include <iostream>
#include <mutex>

namespace relume::log {
namespace {
std::mutex& sinkMutex() {
    static std::mutex m;
    return m;
}
Sink& currentSink() {
    static Sink sink = [](Level level, const std::string& message) {
        if (level >= Level::Warning)
            std::cerr << (level == Level::Warning ? "warning: " : "error: ") << message << '\n';
    };
    return sink;
}
}  // namespace

void setSink(Sink sink) {
    std::lock_guard lock(sinkMutex());
    currentSink() = std::move(sink);
}

void write(Level level, const std::string& message) {
    std::lock_guard lock(sinkMutex());
    if (currentSink()) currentSink()(level, message);
}

}  // namespace relume::log
