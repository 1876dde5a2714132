// pond_registry.h: the live ponds by name. A pond is created on its first
// join and removed a while after its last viewer leaves
// (limits.pond_linger_s); REST finds ponds here but never creates one.
#pragma once

#include "pond.h"

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace pond {

class pond_registry {
  public:
    pond_registry(const server_limits& lim, std::function<void()> wake) : lim_(lim), wake_(std::move(wake)) {}
    std::shared_ptr<live_pond> get_or_create(const std::string& name);
    std::shared_ptr<live_pond> find(const std::string& name) const;
    std::vector<std::shared_ptr<live_pond>> all() const;
    void sweep(steady_clock::time_point now);

  private:
    const server_limits lim_;
    std::function<void()> wake_;
    mutable std::mutex mu_;
    std::map<std::string, std::shared_ptr<live_pond>> ponds_;
};

// "default", or 1..64 of [A-Za-z0-9_.-]; throws proto_error (field "pond").
void check_pond_name(const std::string& name);

} // namespace pond
