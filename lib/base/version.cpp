#include "base/version.h"

#include "relume_version.inc"  // generated at every build; only this file depends on it

namespace relume::version {

std::string number() { return RELUME_VERSION_STRING; }
std::string commit() { return RELUME_VERSION_COMMIT; }
std::string date() { return RELUME_VERSION_DATE; }
bool modified() { return RELUME_VERSION_DIRTY != 0; }

std::string describe() {
    std::string s = number() + " (commit " + commit();
    if (!date().empty()) s += " of " + date();
    if (modified()) s += ", with local changes";
    return s + ")";
}

}  // namespace relume::version
