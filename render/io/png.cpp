// png.cpp: PNG encode and decode through libpng, in memory. libpng reports
// errors by longjmp; no C++ object is created between setjmp and the calls
// that may jump, so nothing is skipped.
#include "image.h"

#include <csetjmp>
#include <cstring>
#include <png.h>
#include <zlib.h>

namespace pond {

namespace {

void write_to_string(png_structp png, png_bytep data, png_size_t len) {
    auto* out = static_cast<std::string*>(png_get_io_ptr(png));
    out->append(reinterpret_cast<const char*>(data), len);
}
void no_flush(png_structp) {}

struct error_slot {
    char message[256] = "";
};
void on_error(png_structp png, png_const_charp msg) {
    auto* slot = static_cast<error_slot*>(png_get_error_ptr(png));
    std::snprintf(slot->message, sizeof slot->message, "%s", msg);
    png_longjmp(png, 1);
}
void on_warning(png_structp, png_const_charp) {}

// rows: `height` pointers to rows of `bytes_per_row` bytes.
bool encode(std::string& out, int width, int height, int bit_depth, int color_type,
            png_bytep* rows, error_slot& err) {
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &err, on_error, on_warning);
    if (!png) return false;
    png_infop info = png_create_info_struct(png);
    if (!info || setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        return false;
    }
    png_set_write_fn(png, &out, write_to_string, no_flush);
    // Speed over size: frames are streamed, not archived. Measured in docs/core.md.
    png_set_compression_level(png, 1);
    png_set_compression_strategy(png, Z_RLE);
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
    png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height),
                 bit_depth, color_type, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
                 PNG_FILTER_TYPE_DEFAULT);
    png_write_info(png, info);
    png_write_image(png, rows);
    png_write_end(png, nullptr);
    png_destroy_write_struct(&png, &info);
    return true;
}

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

std::string encode_png_rgb8(int width, int height, const std::uint8_t* rgb) {
    std::string out;
    out.reserve(static_cast<std::size_t>(width) * height + 1024);
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    for (int y = 0; y < height; ++y)
        rows[static_cast<std::size_t>(y)] = const_cast<png_bytep>(rgb + static_cast<std::size_t>(y) * width * 3);
    error_slot err;
    if (!encode(out, width, height, 8, PNG_COLOR_TYPE_RGB, rows.data(), err))
        throw io_error(std::string("png: ") + err.message);
    return out;
}

std::string encode_png_grey16(int width, int height, const std::uint16_t* grey) {
    // PNG stores 16-bit samples big-endian.
    std::vector<std::uint8_t> be(static_cast<std::size_t>(width) * height * 2);
    for (std::size_t k = 0; k < be.size() / 2; ++k) {
        be[2 * k] = static_cast<std::uint8_t>(grey[k] >> 8);
        be[2 * k + 1] = static_cast<std::uint8_t>(grey[k] & 0xff);
    }
    std::vector<png_bytep> rows(static_cast<std::size_t>(height));
    for (int y = 0; y < height; ++y) rows[static_cast<std::size_t>(y)] = be.data() + static_cast<std::size_t>(y) * width * 2;
    std::string out;
    error_slot err;
    if (!encode(out, width, height, 16, PNG_COLOR_TYPE_GRAY, rows.data(), err))
        throw io_error(std::string("png: ") + err.message);
    return out;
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
