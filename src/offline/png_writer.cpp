#include "fatgraph/offline/png_writer.h"

#include <png.h>

#include <algorithm>
#include <ostream>

#include "fatgraph/core/assert.h"
#include "fatgraph/core/atomic_file.h"

namespace fg {

RgbImage::RgbImage(int w, int h, unsigned char r, unsigned char g, unsigned char b)
    : width(w), height(h), rgb(static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3) {
  FG_ASSERT(w >= 1 && h >= 1, "RgbImage: at least one pixel");
  fill(0, 0, w, h, r, g, b);
}

void RgbImage::fill(int x0, int y0, int x1, int y1, unsigned char r, unsigned char g,
                    unsigned char b) {
  x0 = std::max(x0, 0);
  y0 = std::max(y0, 0);
  x1 = std::min(x1, width);
  y1 = std::min(y1, height);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      unsigned char* p =
          rgb.data() + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                        static_cast<std::size_t>(x)) *
                           3;
      p[0] = r;
      p[1] = g;
      p[2] = b;
    }
}

namespace {

void write_to_stream(png_structp png, png_bytep data, png_size_t length) {
  auto* out = static_cast<std::ostream*>(png_get_io_ptr(png));
  out->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(length));
}

void flush_stream(png_structp png) { static_cast<std::ostream*>(png_get_io_ptr(png))->flush(); }

// libpng reports errors by longjmp; nothing with a destructor lives in here.
bool encode(std::ostream* out, const RgbImage& image) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, out, write_to_stream, flush_stream);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const unsigned char* base = image.rgb.data();
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, const_cast<png_bytep>(base + static_cast<std::size_t>(y) * 3 *
                                                        static_cast<std::size_t>(image.width)));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

Status write_png(const std::string& path, const RgbImage& image) {
  if (image.width < 1 || image.height < 1) return Error{path, 0, "cannot write an empty picture"};
  if (image.rgb.size() !=
      static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height) * 3)
    return Error{path, 0, "picture data does not match its size"};
  return write_file_atomically(path, [&](std::ostream& out) -> Status {
    if (!encode(&out, image)) return Error{path, 0, "cannot encode the PNG", ErrorCode::kIo};
    return Ok{};
  });
}

}  // namespace fg
