#include "io/lp_file.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "io/atomic_file.h"
#include "model/light.h"

namespace relume::io {

namespace {
std::string lower(std::string s) {
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
    return s;
}
std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    const auto e = s.find_last_not_of(" \t\r\n");
    return s.substr(b, e - b + 1);
}
}  // namespace

std::string baseNameOf(const std::string& anyPath) {
    const auto pos = anyPath.find_last_of("/\\");
    return pos == std::string::npos ? anyPath : anyPath.substr(pos + 1);
}

const LpEntry* LpFile::find(const std::string& baseName) const {
    for (const auto& e : entries)
        if (e.baseName == baseName) return &e;
    const std::string l = lower(baseName);
    for (const auto& e : entries)
        if (lower(e.baseName) == l) return &e;
    return nullptr;
}

Expected<LpFile> parseLp(const std::string& text, const std::string& sourceName) {
    std::istringstream in(text);
    std::string line;
    LpFile lp;
    int lineNo = 0;
    long declared = -1;
    while (std::getline(in, line)) {
        ++lineNo;
        const std::string t = trim(line);
        if (t.empty()) continue;
        if (declared < 0) {
            char* end = nullptr;
            declared = std::strtol(t.c_str(), &end, 10);
            if (end == t.c_str() || *end != '\0' || declared < 0)
                return fail(sourceName + ": line " + std::to_string(lineNo) +
                            ": expected the number of lights, found \"" + t + "\"");
            std::string raw = line;
            if (!raw.empty() && raw.back() == '\r') raw.pop_back();
            if (raw != t) lp.notes.push_back("the count line has extra spaces (ignored)");
            continue;
        }
        // Parse the last three fields as numbers; the rest (which may hold spaces) is the path.
        std::vector<std::string> fields;
        std::istringstream ls(t);
        for (std::string f; ls >> f;) fields.push_back(f);
        if (fields.size() < 4)
            return fail(sourceName + ": line " + std::to_string(lineNo) +
                        ": expected `filename x y z`, found \"" + t + "\"");
        Eigen::Vector3d d;
        for (int k = 0; k < 3; ++k) {
            const std::string& f = fields[fields.size() - 3 + k];
            char* end = nullptr;
            d[k] = std::strtod(f.c_str(), &end);
            if (end == f.c_str() || *end != '\0' || !std::isfinite(d[k]))
                return fail(sourceName + ": line " + std::to_string(lineNo) + ": \"" + f +
                            "\" is not a finite number");
        }
        // The path is what precedes the last three fields (it may itself hold spaces and digits).
        std::size_t cut = t.size();
        for (int k = 0; k < 3; ++k) {
            cut = t.find_last_not_of(" \t", cut - 1);
            cut = t.find_last_of(" \t", cut);
        }
        std::string path = trim(t.substr(0, cut));
        // Path may be quoted when it holds spaces.
        if (path.size() >= 2 && path.front() == '"' && path.back() == '"') path = path.substr(1, path.size() - 2);
        auto unit = model::normalizedDirection(d);  // overflow-safe: 1e300 is a direction too
        if (!unit)
            return fail(sourceName + ": line " + std::to_string(lineNo) + ": the light for " + path + ": " +
                        unit.error().message);
        lp.entries.push_back({path, baseNameOf(path), *unit, d.stableNorm()});
    }
    if (declared < 0) return fail(sourceName + ": the file is empty (expected a count line)");
    lp.declaredCount = declared;
    if (lp.entries.empty()) return fail(sourceName + ": no light entries");
    if (static_cast<std::size_t>(declared) != lp.entries.size())
        lp.notes.push_back("the count line says " + std::to_string(declared) + " lights but " +
                           std::to_string(lp.entries.size()) + " are listed (all listed are used)");
    double minLen = 1e9, maxLen = 0;
    for (const auto& e : lp.entries) {
        minLen = std::min(minLen, e.lengthAsRead);
        maxLen = std::max(maxLen, e.lengthAsRead);
    }
    if (maxLen - 1 > 1e-3 || 1 - minLen > 1e-3) {
        std::ostringstream s;
        s << std::fixed << std::setprecision(2) << "light vectors are not unit length (" << minLen
          << "–" << maxLen << "): normalised";
        lp.notes.push_back(s.str());
    }
    std::vector<std::string> names;
    for (const auto& e : lp.entries) names.push_back(e.baseName);
    std::sort(names.begin(), names.end());
    if (std::adjacent_find(names.begin(), names.end()) != names.end())
        return fail(sourceName + ": the same image is listed twice");
    return lp;
}

Expected<LpFile> readLp(const std::filesystem::path& path) {
    auto text = readFile(path);
    if (!text) return std::unexpected(text.error());
    return parseLp(*text, path.string());
}

Status writeLp(const std::filesystem::path& path, const std::vector<LpEntry>& entries) {
    std::ostringstream out;
    out << entries.size() << "\n" << std::setprecision(9);
    for (const auto& e : entries)
        out << e.path << " " << e.light.x() << " " << e.light.y() << " " << e.light.z() << "\n";
    return writeFileAtomic(path, out.str());
}

}  // namespace relume::io
