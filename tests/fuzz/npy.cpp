// npy.cpp: fuzz target for .npy reading (decode_npy, render/io/npy.cpp), the
// parser behind a REST "heightfield" (base64 .npy) and the CLI's --heightfield.
// Only io_error is expected. Invariants: an accepted array is N x N with
// 1 <= N <= 4096, and encode_npy -> decode_npy gives back the same bits.
#include "fuzz_check.h"

#include "io/image.h"

#include <cstring>
#include <string_view>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    std::string_view bytes(reinterpret_cast<const char*>(data), size);
    pond::field f;
    try {
        f = pond::decode_npy(bytes);
    } catch (const pond::io_error&) {
        return 0;
    }
    FUZZ_CHECK(f.n >= 1 && f.n <= 4096);
    FUZZ_CHECK(f.size() == static_cast<std::size_t>(f.n) * f.n);
    FUZZ_CHECK(f.size() * 4 <= size); // at least 4 bytes of input per sample
    pond::field g = pond::decode_npy(pond::encode_npy(f)); // must not throw
    FUZZ_CHECK(g.n == f.n);
    FUZZ_CHECK(std::memcmp(g.v.data(), f.v.data(), f.size() * sizeof(float)) == 0);
    return 0;
}
