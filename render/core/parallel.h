// parallel.h: one dispatch point for CPU parallelism. parallel_for splits
// [0, n) into contiguous chunks over a persistent pool of worker threads (one
// per CPU this process may use, or POND_THREADS); the caller's thread takes a
// chunk too.
#pragma once

#include "field.h"

#include <algorithm>
#include <functional>
#include <utility>
#include <vector>

namespace pond {

// Calls body(begin, end) on disjoint ranges that cover [0, n).
void parallel_for(int n, const std::function<void(int, int)>& body);
int worker_count();

// From now on, parallel_for on the calling thread uses a second pool, the
// background one, made by the first thread that asks for it: a server's
// background lane (REST renders, heavy ponds) lowers its own priority and
// then calls this, so that its workers inherit that priority and the live
// lane's pool is never taken by background work.
void use_background_pool();

// The foreground (a server's live lane, while it renders and encodes a
// frame): while one of these lives, background threads (a background pool's
// and the thread that called use_background_pool) pause at their next
// check_stop() until it ends (parallel.cpp says how long at most).
class foreground_scope {
  public:
    foreground_scope();
    ~foreground_scope();
    foreground_scope(const foreground_scope&) = delete;
    foreground_scope& operator=(const foreground_scope&) = delete;
};
// Waits while the foreground renders, on a background thread; else returns at once.
void give_way();

// A field summed from deposits made in parallel: min(n, workers) chunks of
// the rows [0, n), each calling rows(out, j_begin, j_end) into its own zeroed
// n x n field (a deposit may land on any row), then the chunks added in
// order, so that the sum is the same run to run for one worker count.
template <class Rows> field sum_of_row_chunks(int n, const Rows& rows) {
    const int chunks = std::min(n, worker_count());
    std::vector<field> acc(static_cast<std::size_t>(chunks));
    parallel_for(chunks, [&](int c0, int c1) {
        for (int c = c0; c < c1; ++c) {
            field& out = acc[static_cast<std::size_t>(c)];
            out = field(n, 0.0f);
            rows(out, static_cast<int>(static_cast<long long>(n) * c / chunks),
                 static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks));
        }
    });
    field e = std::move(acc[0]);
    for (int c = 1; c < chunks; ++c)
        for (std::size_t k = 0; k < e.size(); ++k) e.v[k] += acc[static_cast<std::size_t>(c)].v[k];
    return e;
}

} // namespace pond
