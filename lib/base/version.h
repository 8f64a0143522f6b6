#pragma once
// The version of this build, from git at build time (cmake/version.cmake): what `relume --version`
// and the studio's About box print, and what the Debian packages are versioned by.
#include <string>

namespace relume::version {

// "0.1.0" at a release tag, else the snapshot "0.1.0~git<commits>.<hash>".
std::string number();
// The commit's short hash ("unknown" outside a git checkout), and its date (YYYY-MM-DD, or empty).
std::string commit();
std::string date();
// The working tree differed from the commit when this was built.
bool modified();
// "0.1.0~git415.abc1234 (commit abc1234 of 2026-12-20, with local changes)".
std::string describe();

}  // namespace relume::version
