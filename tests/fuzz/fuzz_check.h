// fuzz_check.h: the one assertion the fuzz targets use. A broken invariant
// prints what broke and aborts, which libFuzzer reports as a crash and the
// replay program (replay_main.cpp) as a failed test.
#pragma once

#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond)                                                                   \
    do {                                                                                   \
        if (!(cond)) {                                                                     \
            std::fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond); \
            std::abort();                                                                  \
        }                                                                                  \
    } while (0)
