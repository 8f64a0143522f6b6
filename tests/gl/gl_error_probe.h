#pragma once
// Makes one GL error on the current context (a buffer name that was never generated) and returns
// what reached the log meanwhile: the check that a context routes GL debug output to the log.
#include <string>
#include <vector>

namespace relume::test {

std::vector<std::string> logLinesOfAGlError();

}  // namespace relume::test
