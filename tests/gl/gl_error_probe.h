#pragma once
// What reaches the log while a GPU test runs, and one GL error made on purpose: the checks that a
// context routes GL debug output to the log and that no GPU stage fell back with a warning.
#include <string>
#include <vector>

#include "base/log.h"

namespace relume::test {

// Collects the log's warnings and errors while it lives; then the default sink (stderr) again.
class LogCapture {
public:
    LogCapture();
    ~LogCapture();
    LogCapture(const LogCapture&) = delete;
    LogCapture& operator=(const LogCapture&) = delete;
    const std::vector<std::string>& warnings() const { return m_warnings; }

private:
    std::vector<std::string> m_warnings;
};

// Makes one GL error on the current context (a buffer name that was never generated) and returns
// the warnings logged meanwhile.
std::vector<std::string> warningsOfAGlError();

}  // namespace relume::test
