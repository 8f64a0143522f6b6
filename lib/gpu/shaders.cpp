#include "gpu/shaders.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace relume::gpu {
namespace detail {
extern const std::pair<std::string_view, std::string_view> kEmbeddedShaders[];
extern const std::size_t kEmbeddedShaderCount;
}  // namespace detail

namespace {

Expected<std::string> rawSource(std::string_view name) {
    if (const char* dir = std::getenv("RELUME_SHADER_DIR")) {
        std::ifstream in(std::string(dir) + "/" + std::string(name));
        if (!in) return fail("shader " + std::string(name) + " not found in RELUME_SHADER_DIR=" + dir);
        std::ostringstream text;
        text << in.rdbuf();
        return text.str();
    }
    for (std::size_t i = 0; i < detail::kEmbeddedShaderCount; ++i)
        if (detail::kEmbeddedShaders[i].first == name) return std::string(detail::kEmbeddedShaders[i].second);
    return fail("no shader named " + std::string(name) + " is built in");
}

Expected<std::string> expand(std::string_view name, int depth) {
    if (depth > 8) return fail("shader " + std::string(name) + ": #include nested too deep");
    auto text = rawSource(name);
    if (!text) return text;
    std::istringstream lines(*text);
    std::string out, line;
    while (std::getline(lines, line)) {
        const auto first = line.find("#include \"");
        if (first != std::string::npos && line.find_first_not_of(" \t") == first) {
            const auto end = line.find('"', first + 10);
            auto included = expand(line.substr(first + 10, end - first - 10), depth + 1);
            if (!included) return failWithContext(included.error(), std::string(name) + ": ");
            out += *included + "\n";
        } else {
            out += line + "\n";
        }
    }
    return out;
}

}  // namespace

Expected<std::string> shaderSource(std::string_view name) { return expand(name, 0); }

Expected<ComputeProgram> loadComputeProgram(std::string_view name, const std::vector<std::string>& defines) {
    auto source = shaderSource(name);
    if (!source) return std::unexpected(source.error());
    return ComputeProgram::create(name, *source, defines);
}

}  // namespace relume::gpu
