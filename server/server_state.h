// server_state.h: what every connection shares: the configuration, the
// renderer and the pond registry, the viewer count, and the list of live
// sessions that a shutdown closes.
#pragma once

#include "pond_registry.h"
#include "renderer.h"
#include "server.h"

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace pond {

// Every connection can be asked to end: an idle one closes at once, a busy
// one after its response (HTTP) or with going_away (WebSocket).
class session_base {
  public:
    virtual ~session_base() = default;
    virtual void shutdown() = 0;
};

// Refills `rate` tokens a second up to `rate` (one second's worth of burst).
struct token_bucket {
    double tokens = -1;
    std::chrono::steady_clock::time_point last{};
    bool take(double rate) {
        auto now = std::chrono::steady_clock::now();
        if (tokens < 0) tokens = rate;
        else tokens = std::min(rate, tokens + rate * std::chrono::duration<double>(now - last).count());
        last = now;
        if (tokens < 1) return false;
        tokens -= 1;
        return true;
    }
};

struct server_state {
    explicit server_state(const server_config& c) : cfg(c) {}
    const server_config cfg;
    std::string web_dir; // resolved; empty: no static client
    renderer* render = nullptr;
    pond_registry* ponds = nullptr;
    std::atomic<int> viewers{0};
    std::atomic<std::uint64_t> next_viewer{1};
    std::atomic<bool> stopping{false};

    std::uint64_t add_session(std::weak_ptr<session_base> s) {
        std::lock_guard lk(mu_);
        auto id = next_session_++;
        sessions_[id] = std::move(s);
        return id;
    }
    void remove_session(std::uint64_t id) {
        std::lock_guard lk(mu_);
        sessions_.erase(id);
    }
    void shutdown_all() {
        std::map<std::uint64_t, std::weak_ptr<session_base>> copy;
        {
            std::lock_guard lk(mu_);
            copy = sessions_;
        }
        for (auto& [id, w] : copy)
            if (auto s = w.lock()) s->shutdown();
    }
    // REST impulses: one bucket per client address.
    bool take_rest_impulse(const std::string& client) {
        std::lock_guard lk(mu_);
        if (buckets_.size() > 4096) buckets_.clear(); // bounded memory against address churn
        return buckets_[client].take(cfg.limits.impulse_rate);
    }

  private:
    std::mutex mu_;
    std::uint64_t next_session_ = 1;
    std::map<std::uint64_t, std::weak_ptr<session_base>> sessions_;
    std::map<std::string, token_bucket> buckets_;
};

} // namespace pond
