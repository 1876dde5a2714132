// parallel.h: one dispatch point for CPU parallelism. parallel_for splits
// [0, n) into contiguous chunks over a persistent pool of worker threads (one
// per CPU this process may use, or POND_THREADS); the caller's thread takes a
// chunk too.
#pragma once

#include <functional>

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

} // namespace pond
