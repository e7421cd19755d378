// Writing a cairo drawing as PNG or SVG, atomically (private to offline).
// Every picture of the library draws through one callback into whichever
// surface the caller asked for, so PNG and SVG always show the same thing.
#pragma once

#include <cairo.h>

#include <functional>
#include <string>

#include "fatgraph/core/error.h"

namespace fg::picture {

using Draw = std::function<void(cairo_t*)>;

// `width` × `height` pixels (PNG, white background under the drawing) or
// points (SVG). Preconditions: 1 <= width, height <= 32768.
Status write_png(const std::string& path, int width, int height, const Draw& draw);
Status write_svg(const std::string& path, double width, double height, const Draw& draw);

// Writes by the file's extension: ".svg" gives SVG, anything else PNG.
Status write_by_extension(const std::string& path, int width, int height, const Draw& draw);

// Text helpers shared by the pictures (DejaVu Sans, as the setup installs).
void use_font(cairo_t* cr, double size, bool bold = false);
void text_at(cairo_t* cr, double x, double y, const std::string& s);
double text_width(cairo_t* cr, const std::string& s);
// `s` cut with a trailing "…" to fit `max_width` at the current font.
std::string fit_text(cairo_t* cr, const std::string& s, double max_width);

// A round step (1, 2 or 5 times a power of ten) of at least `minimum`.
double round_step(double minimum);

}  // namespace fg::picture
