// pond_registry.cpp: the ponds by name, and the rule for a pond's name (see
// pond_registry.h).
#include "pond_registry.h"

#include "log.h"
#include "metrics.h"

#include <cctype>

namespace pond {

void check_pond_name(const std::string& name) {
    bool ok = !name.empty() && name.size() <= 64;
    for (char c : name)
        ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
    if (!ok)
        throw proto_error("bad_request", "pond",
                          "pond: must be 1 to 64 of A-Z a-z 0-9 _ - ., got '" + clip_utf8(name, 80) + "'");
}

std::shared_ptr<live_pond> pond_registry::get_or_create(const std::string& name) {
    std::lock_guard lk(mu_);
    auto& p = ponds_[name];
    if (!p) {
        p = std::make_shared<live_pond>(name, lim_, wake_);
        server_metrics().ponds = static_cast<int>(ponds_.size());
        log_line("pond " + name + " created");
    }
    return p;
}

std::shared_ptr<live_pond> pond_registry::find(const std::string& name) const {
    std::lock_guard lk(mu_);
    auto it = ponds_.find(name);
    return it == ponds_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<live_pond>> pond_registry::all() const {
    std::lock_guard lk(mu_);
    std::vector<std::shared_ptr<live_pond>> out;
    for (auto& [n, p] : ponds_) out.push_back(p);
    return out;
}

void pond_registry::sweep(steady_clock::time_point now) {
    std::lock_guard lk(mu_);
    for (auto it = ponds_.begin(); it != ponds_.end();) {
        auto since = it->second->empty_since();
        if (since && now - *since >= std::chrono::duration_cast<steady_clock::duration>(
                                         std::chrono::duration<double>(lim_.pond_linger_s))) {
            log_line("pond " + it->first + " removed (no viewers for " +
                     std::to_string(static_cast<int>(lim_.pond_linger_s)) + " s)");
            it = ponds_.erase(it);
        } else {
            ++it;
        }
    }
    server_metrics().ponds = static_cast<int>(ponds_.size());
}

} // namespace pond
