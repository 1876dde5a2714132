// png16_roundtrip.cpp: fuzz target for the 16-bit grey PNG writer against
// libpng's reader: encode_png_grey16 -> decode_png must give back exactly the
// samples, for fuzzer-chosen sizes and values. The writer is our own (filter,
// parallel deflate slices, Adler-32 combine), so this checks it, not libpng.
// Input: width-1 (1 byte), height-1 (2 bytes LE; at most 16384 pixels), then samples (LE, repeated
// cyclically, zeros if none). Heights above 64 rows exercise several slices.
#include "fuzz_check.h"

#include "io/image.h"

#include <cstring>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 3) return 0;
    const int width = data[0] + 1;                               // 1..256
    const int height = ((data[1] | (data[2] << 8)) % 1024) + 1;  // 1..1024
    if (static_cast<long>(width) * height > 16384) return 0;     // keep one run fast
    const std::uint8_t* s = data + 3;
    const std::size_t ns = (size - 3) / 2;
    std::vector<std::uint16_t> grey(static_cast<std::size_t>(width) * height);
    for (std::size_t k = 0; k < grey.size(); ++k)
        grey[k] = ns ? static_cast<std::uint16_t>(s[2 * (k % ns)] | (s[2 * (k % ns) + 1] << 8)) : 0;

    std::string png = pond::encode_png_grey16(width, height, grey.data());
    pond::png_image img = pond::decode_png(png); // must not throw
    FUZZ_CHECK(img.width == width && img.height == height);
    FUZZ_CHECK(img.channels == 1 && img.bit_depth == 16);
    FUZZ_CHECK(img.samples.size() == grey.size());
    FUZZ_CHECK(std::memcmp(img.samples.data(), grey.data(), grey.size() * 2) == 0);
    return 0;
}
