#include "cmd_bench_rti.h"

#include <iomanip>
#include <iostream>

#include "lab/rti_protocol.h"

namespace relume::cli {
namespace fs = std::filesystem;
using nlohmann::json;

Expected<json> runRtiBench(const RtiBenchArgs& a, const Job& job) {
    std::vector<std::string> items = a.items;
    if (items.empty())
        items = a.quick ? std::vector<std::string>{"item3"}
                        : std::vector<std::string>{"item1", "item2", "item3", "item5", "item6", "item8", "item9", "item12"};
    std::vector<lab::RtiCandidate> candidates;
    for (auto m : model::allModels())
        for (auto d : {model::FitDomain::Linear, model::FitDomain::Srgb}) candidates.push_back({m, d});
    json out = json::array();
    for (const auto& item : items) {
        auto r = lab::runRtiProtocol(a.work / ("rti-protocol-" + item), a.data / "realrti" / item, candidates,
                                          true, job);
        if (!r) return std::unexpected(r.error());
        json rows = json::array();
        if (!a.json)
            std::cout << item << ": " << r->fitPhotos << " fit + " << r->controlPhotos << " control photos, "
                      << r->vertices << " vertices\n";
        for (const auto& c : r->candidates) {
            const int floats = model::modelInfo(c.model).floats();
            rows.push_back({{"model", std::string(model::modelName(c.model))},
                            {"domain", std::string(model::domainName(c.domain))},
                            {"auto", c.automatic},
                            {"floats", floats},
                            {"control_psnr_srgb", c.psnrSrgb},
                            {"fit_seconds", c.fitSeconds},
                            {"fitted", c.fitted},
                            {"under_determined", c.underDetermined},
                            {"unobserved", c.unobserved}});
            if (!a.json)
                std::cout << "  " << std::left << std::setw(6) << (c.automatic ? "auto" : "") << std::setw(11)
                          << model::modelName(c.model) << std::setw(8) << model::domainName(c.domain) << std::right
                          << std::setw(3) << floats << " floats  " << std::fixed << std::setprecision(2)
                          << c.psnrSrgb << " dB  fit " << c.fitSeconds << " s" << std::endl;
        }
        out.push_back({{"item", item}, {"fit_photos", r->fitPhotos}, {"control_photos", r->controlPhotos},
                       {"vertices", r->vertices}, {"models", rows}});
    }
    return out;
}

}  // namespace relume::cli
