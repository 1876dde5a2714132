// png.cpp: PNG in memory. Encoding writes the container itself over zlib, in
// parallel slices (speed matters: every streamed frame is one). Decoding goes
// through libpng, which reports errors by longjmp; no C++ object is created
// between setjmp and the calls that may jump, so nothing is skipped.
#include "image.h"

#include "../core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>

#include <csetjmp>
#include <cstring>
#include <png.h>
#include <zlib.h>

namespace pond {

namespace {

struct error_slot {
    char message[256] = "";
};
void on_error(png_structp png, png_const_charp msg) {
    auto* slot = static_cast<error_slot*>(png_get_error_ptr(png));
    std::snprintf(slot->message, sizeof slot->message, "%s", msg);
    png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

struct read_cursor {
    const unsigned char* data;
    std::size_t size, pos;
};
void read_from_memory(png_structp png, png_bytep out, png_size_t len) {
    auto* c = static_cast<read_cursor*>(png_get_io_ptr(png));
    if (len > c->size - c->pos) png_error(png, "truncated PNG");
    std::memcpy(out, c->data + c->pos, len);
    c->pos += len;
}

} // namespace

namespace {

void put32(std::string& out, std::uint32_t v) {
    out += static_cast<char>(v >> 24), out += static_cast<char>(v >> 16);
    out += static_cast<char>(v >> 8), out += static_cast<char>(v);
}

void put_chunk(std::string& out, const char type[4], std::string_view data) {
    put32(out, static_cast<std::uint32_t>(data.size()));
    std::size_t at = out.size();
    out.append(type, 4);
    out.append(data);
    uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(out.data() + at), static_cast<uInt>(4 + data.size()));
    put32(out, static_cast<std::uint32_t>(crc));
}

// One row filtered (PNG filter types 0-4) into dst; `up` is the row above (none on the first).
void filter_row(int type, std::uint8_t* dst, const std::uint8_t* cur, const std::uint8_t* up, int row_bytes, int bpp) {
    const int n = row_bytes;
    switch (type) {
        case 0: std::memcpy(dst, cur, static_cast<std::size_t>(n)); break;
        case 1:
            for (int k = 0; k < n; ++k) dst[k] = static_cast<std::uint8_t>(cur[k] - (k >= bpp ? cur[k - bpp] : 0));
            break;
        case 2:
            if (!up) std::memcpy(dst, cur, static_cast<std::size_t>(n));
            else
                for (int k = 0; k < n; ++k) dst[k] = static_cast<std::uint8_t>(cur[k] - up[k]);
            break;
        case 3:
            for (int k = 0; k < n; ++k) {
                int a = k >= bpp ? cur[k - bpp] : 0, b = up ? up[k] : 0;
                dst[k] = static_cast<std::uint8_t>(cur[k] - ((a + b) >> 1));
            }
            break;
        default:
            for (int k = 0; k < n; ++k) {
                int a = k >= bpp ? cur[k - bpp] : 0, b = up ? up[k] : 0, c = up && k >= bpp ? up[k - bpp] : 0;
                int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
                int pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
                dst[k] = static_cast<std::uint8_t>(cur[k] - pred);
            }
            break;
    }
}

// libpng's heuristic: the filter whose bytes, read as signed, sum smallest in magnitude.
int pick_filter(std::uint8_t* scratch, const std::uint8_t* cur, const std::uint8_t* up, int row_bytes, int bpp) {
    int best = 0;
    long best_sum = -1;
    for (int t = 0; t < 5; ++t) {
        filter_row(t, scratch, cur, up, row_bytes, bpp);
        long sum = 0;
        for (int k = 0; k < row_bytes; ++k) sum += std::abs(static_cast<int>(static_cast<std::int8_t>(scratch[k])));
        if (best_sum < 0 || sum < best_sum) best = t, best_sum = sum;
    }
    return best;
}

// Writes a PNG of `height` rows of `row_bytes` bytes (`bpp` bytes a pixel),
// filtered and deflated as `set` says. The zlib stream is deflated in slices
// on the worker pool: each slice is raw deflate ended by a sync flush (so
// slices concatenate), the Adler-32 checksums are combined. Frames are
// streamed, not archived: docs/frames.md measures the settings.
std::string write_png(int width, int height, int bit_depth, int color_type, int row_bytes, int bpp,
                      const std::uint8_t* pixels, const png_settings& set) {
    if (set.level < 0 || set.level > 9 || set.strategy < 0 || set.strategy > 4)
        throw io_error("png: zlib level must be 0..9 and strategy 0..4");
    const std::size_t stride = static_cast<std::size_t>(row_bytes) + 1;
    std::string filtered(stride * static_cast<std::size_t>(height), '\0');
    const int slices = std::max(1, std::min(worker_count(), height / 64));
    std::vector<std::string> packed(static_cast<std::size_t>(slices));
    std::vector<uLong> adler(static_cast<std::size_t>(slices));
    std::vector<std::size_t> length(static_cast<std::size_t>(slices));
    std::atomic<bool> failed{false}; // set from the pool's threads
    parallel_for(slices, [&](int s0, int s1) {
        std::vector<std::uint8_t> scratch(set.filter == png_filter::adaptive ? static_cast<std::size_t>(row_bytes) : 0);
        for (int sl = s0; sl < s1; ++sl) {
            int y0 = static_cast<int>(static_cast<long long>(height) * sl / slices);
            int y1 = static_cast<int>(static_cast<long long>(height) * (sl + 1) / slices);
            for (int y = y0; y < y1; ++y) {
                auto* dst = reinterpret_cast<std::uint8_t*>(filtered.data()) + stride * static_cast<std::size_t>(y);
                const std::uint8_t* cur = pixels + static_cast<std::size_t>(y) * row_bytes;
                const std::uint8_t* up = y > 0 ? cur - row_bytes : nullptr;
                int type = set.filter == png_filter::adaptive ? pick_filter(scratch.data(), cur, up, row_bytes, bpp)
                                                              : static_cast<int>(set.filter);
                dst[0] = static_cast<std::uint8_t>(type);
                filter_row(type, dst + 1, cur, up, row_bytes, bpp);
            }
            const auto* in = reinterpret_cast<const Bytef*>(filtered.data()) + stride * static_cast<std::size_t>(y0);
            const std::size_t in_len = stride * static_cast<std::size_t>(y1 - y0);
            std::size_t idx = static_cast<std::size_t>(sl);
            adler[idx] = adler32(adler32(0L, nullptr, 0), in, static_cast<uInt>(in_len));
            length[idx] = in_len;
            z_stream z{};
            if (deflateInit2(&z, set.level, Z_DEFLATED, -15, 8, set.strategy) != Z_OK) {
                failed = true;
                continue;
            }
            std::string& out = packed[idx];
            out.resize(deflateBound(&z, static_cast<uLong>(in_len)) + 16);
            z.next_in = const_cast<Bytef*>(in);
            z.avail_in = static_cast<uInt>(in_len);
            z.next_out = reinterpret_cast<Bytef*>(out.data());
            z.avail_out = static_cast<uInt>(out.size());
            int rc = deflate(&z, sl + 1 == slices ? Z_FINISH : Z_SYNC_FLUSH);
            if (rc != (sl + 1 == slices ? Z_STREAM_END : Z_OK) || z.avail_in != 0) failed = true;
            out.resize(out.size() - z.avail_out);
            deflateEnd(&z);
        }
    });
    if (failed) throw io_error("png: deflate failed");
    uLong sum = adler[0];
    for (std::size_t k = 1; k < adler.size(); ++k)
        sum = adler32_combine(sum, adler[k], static_cast<z_off_t>(length[k]));

    std::string idat;
    std::size_t total = 6;
    for (const std::string& p : packed) total += p.size();
    idat.reserve(total);
    // zlib header: deflate, 32K window, FLEVEL from the level (RFC 1950), FCHECK.
    const int flevel = set.level <= 1 ? 0 : set.level <= 5 ? 1 : set.level == 6 ? 2 : 3;
    int flg = flevel << 6;
    flg += (31 - (0x78 * 256 + flg) % 31) % 31;
    idat += static_cast<char>(0x78), idat += static_cast<char>(flg);
    for (const std::string& p : packed) idat += p;
    put32(idat, static_cast<std::uint32_t>(sum));

    std::string out("\x89PNG\r\n\x1a\n", 8);
    out.reserve(idat.size() + 64);
    std::string ihdr;
    put32(ihdr, static_cast<std::uint32_t>(width));
    put32(ihdr, static_cast<std::uint32_t>(height));
    ihdr += static_cast<char>(bit_depth), ihdr += static_cast<char>(color_type);
    ihdr += '\0', ihdr += '\0', ihdr += '\0'; // deflate, adaptive filtering, no interlace
    put_chunk(out, "IHDR", ihdr);
    put_chunk(out, "IDAT", idat);
    put_chunk(out, "IEND", {});
    return out;
}

} // namespace

// Measured in docs/frames.md (frame_bench): see image.h. RGB: no filter and
// LZ matches (a tone-mapped frame has few colours, which repeat as whole
// triplets), 34% fewer bytes at 256² than level 1 Z_RLE Up. The ramp index:
// Paeth and run lengths, 15% fewer than Up (Z_RLE ignores the level).
png_settings png_rgb8_defaults() { return {2, 0, png_filter::none}; }
png_settings png_grey8_defaults() { return {1, 3, png_filter::paeth}; }

std::string_view to_string(png_filter f) {
    constexpr std::string_view names[] = {"none", "sub", "up", "average", "paeth", "adaptive"};
    return names[static_cast<int>(f)];
}

std::string encode_png_rgb8(int width, int height, const std::uint8_t* rgb) {
    return encode_png_rgb8(width, height, rgb, png_rgb8_defaults());
}
std::string encode_png_rgb8(int width, int height, const std::uint8_t* rgb, const png_settings& s) {
    if (width < 1 || height < 1) throw io_error("png: empty image");
    return write_png(width, height, 8, 2, width * 3, 3, rgb, s);
}

std::string encode_png_grey8(int width, int height, const std::uint8_t* grey) {
    return encode_png_grey8(width, height, grey, png_grey8_defaults());
}
std::string encode_png_grey8(int width, int height, const std::uint8_t* grey, const png_settings& s) {
    if (width < 1 || height < 1) throw io_error("png: empty image");
    return write_png(width, height, 8, 0, width, 1, grey, s);
}

std::string encode_png_grey16(int width, int height, const std::uint16_t* grey) {
    if (width < 1 || height < 1) throw io_error("png: empty image");
    // PNG stores 16-bit samples big-endian.
    std::vector<std::uint8_t> be(static_cast<std::size_t>(width) * height * 2);
    for (std::size_t k = 0; k < be.size() / 2; ++k) {
        be[2 * k] = static_cast<std::uint8_t>(grey[k] >> 8);
        be[2 * k + 1] = static_cast<std::uint8_t>(grey[k] & 0xff);
    }
    return write_png(width, height, 16, 0, width * 2, 2, be.data(), png_settings{});
}

png_image decode_png(std::string_view bytes) {
    if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8))
        throw io_error("png: not a PNG file");
    png_image img;
    error_slot err;
    read_cursor cur{reinterpret_cast<const unsigned char*>(bytes.data()), bytes.size(), 0};
    std::vector<std::uint8_t> raw;
    std::vector<png_bytep> rows;
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &err, on_error, on_warning);
    if (!png) throw io_error("png: out of memory");
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_read_struct(&png, &info, nullptr);
        throw io_error(std::string("png: ") + err.message);
    }
    png_set_read_fn(png, &cur, read_from_memory);
    png_set_user_limits(png, 16384, 16384);
    png_read_info(png, info);
    png_set_palette_to_rgb(png);
    png_set_expand_gray_1_2_4_to_8(png);
    if (png_get_bit_depth(png, info) == 16) png_set_swap(png); // host order (little-endian)
    png_read_update_info(png, info);
    img.width = static_cast<int>(png_get_image_width(png, info));
    img.height = static_cast<int>(png_get_image_height(png, info));
    img.channels = png_get_channels(png, info);
    img.bit_depth = png_get_bit_depth(png, info);
    std::size_t stride = png_get_rowbytes(png, info);
    raw.resize(stride * static_cast<std::size_t>(img.height));
    rows.resize(static_cast<std::size_t>(img.height));
    for (int y = 0; y < img.height; ++y) rows[static_cast<std::size_t>(y)] = raw.data() + stride * static_cast<std::size_t>(y);
    png_read_image(png, rows.data());
    png_read_end(png, nullptr);
    png_destroy_read_struct(&png, &info, nullptr);
    std::size_t count = static_cast<std::size_t>(img.width) * img.height * img.channels;
    img.samples.resize(count);
    if (img.bit_depth == 16)
        for (std::size_t k = 0; k < count; ++k) {
            std::uint16_t v;
            std::memcpy(&v, raw.data() + 2 * k, 2);
            img.samples[k] = v;
        }
    else
        for (std::size_t k = 0; k < count; ++k) img.samples[k] = raw[k];
    return img;
}

} // namespace pond
