// npy_roundtrip.cpp: fuzz target for encode_npy -> decode_npy on
// fuzzer-chosen sizes and float bit patterns (NaN, inf, denormals included):
// the decoded field must be bit-identical. Input: N-1 (1 byte mod 64, N = 1..64),
// then float32 samples (LE, repeated cyclically, zeros if none).
#include "fuzz_check.h"

#include "io/image.h"

#include <cstring>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const int n = data[0] % 64 + 1; // the format does not change with N; keep runs fast
    const std::uint8_t* s = data + 1;
    const std::size_t ns = (size - 1) / 4;
    pond::field f(n);
    for (std::size_t k = 0; k < f.size(); ++k)
        if (ns) std::memcpy(&f.v[k], s + 4 * (k % ns), 4);

    std::string bytes = pond::encode_npy(f);
    FUZZ_CHECK(bytes.size() % 64 == (f.size() * 4) % 64); // header padded to 64 bytes
    pond::field g = pond::decode_npy(bytes); // must not throw
    FUZZ_CHECK(g.n == n);
    FUZZ_CHECK(std::memcmp(g.v.data(), f.v.data(), f.size() * 4) == 0);
    return 0;
}
