#include "cairo_picture.h"

#include <cairo-svg.h>

#include <cmath>
#include <ostream>

#include "fatgraph/core/atomic_file.h"

namespace fg::picture {

namespace {

cairo_status_t to_stream(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::ostream*>(closure);
  out->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(length));
  return *out ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

bool size_ok(double w, double h) { return w >= 1 && h >= 1 && w <= 32768 && h <= 32768; }

}  // namespace

Status write_png(const std::string& path, int width, int height, const Draw& draw) {
  if (!size_ok(width, height)) return Error{path, 0, "picture size outside 1..32768 pixels"};
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, width, height);
  cairo_t* cr = cairo_create(surface);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  draw(cr);
  cairo_destroy(cr);
  const Status written = write_file_atomically(path, [&](std::ostream& out) -> Status {
    if (cairo_surface_write_to_png_stream(surface, to_stream, &out) != CAIRO_STATUS_SUCCESS)
      return Error{path, 0, "cannot write the PNG", ErrorCode::kIo};
    return Ok{};
  });
  cairo_surface_destroy(surface);
  return written;
}

Status write_svg(const std::string& path, double width, double height, const Draw& draw) {
  if (!size_ok(width, height)) return Error{path, 0, "picture size outside 1..32768 points"};
  return write_file_atomically(path, [&](std::ostream& out) -> Status {
    cairo_surface_t* surface = cairo_svg_surface_create_for_stream(to_stream, &out, width, height);
    cairo_t* cr = cairo_create(surface);
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_paint(cr);
    draw(cr);
    cairo_destroy(cr);
    cairo_surface_finish(surface);
    const cairo_status_t st = cairo_surface_status(surface);
    cairo_surface_destroy(surface);
    if (st != CAIRO_STATUS_SUCCESS || !out)
      return Error{path, 0, "cannot write the SVG", ErrorCode::kIo};
    return Ok{};
  });
}

Status write_by_extension(const std::string& path, int width, int height, const Draw& draw) {
  const bool svg = path.size() >= 4 && path.compare(path.size() - 4, 4, ".svg") == 0;
  return svg ? write_svg(path, width, height, draw) : write_png(path, width, height, draw);
}

void use_font(cairo_t* cr, double size, bool bold) {
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

void text_at(cairo_t* cr, double x, double y, const std::string& s) {
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}

double text_width(cairo_t* cr, const std::string& s) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s.c_str(), &e);
  return e.x_advance;
}

std::string fit_text(cairo_t* cr, const std::string& s, double max_width) {
  if (text_width(cr, s) <= max_width) return s;
  // Drop whole UTF-8 characters from the end (continuation bytes are 10xxxxxx).
  std::string cut = s;
  while (!cut.empty()) {
    std::size_t i = cut.size() - 1;
    while (i > 0 && (static_cast<unsigned char>(cut[i]) & 0xC0) == 0x80) --i;
    cut.erase(i);
    if (text_width(cr, cut + "\u2026") <= max_width) return cut + "\u2026";
  }
  return "\u2026";
}

double round_step(double minimum) {
  if (!(minimum > 0.0) || !std::isfinite(minimum)) return 1.0;
  const double p = std::pow(10.0, std::floor(std::log10(minimum)));
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * p >= minimum) return f * p;
  return 10.0 * p;
}

}  // namespace fg::picture
