#include "fatgraph/offline/parameter_picture.h"

#include <cmath>

#include "cairo_picture.h"
#include "fatgraph/offline/parameter_figure.h"

namespace fg {

namespace {

// Renders the shared figure geometry (parameter_figure.h) with cairo.
void draw(cairo_t* cr, const rt::Asset& asset, const Parameterization& p,
          const ParameterPictureOptions& o) {
  ParameterFigureOptions fo;
  fo.size = o.size;
  fo.title = o.title;
  const ParameterFigure fig = parameter_figure(asset, p, fo);
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  for (const FigureItem& item : fig.items) {
    cairo_set_source_rgba(cr, item.colour.r, item.colour.g, item.colour.b, item.colour.a);
    switch (item.kind) {
      case FigureItem::Kind::kCell:
        cairo_rectangle(cr, item.x0, item.y0, item.x1 - item.x0, item.y1 - item.y0);
        cairo_fill(cr);
        break;
      case FigureItem::Kind::kLine:
        cairo_set_line_width(cr, item.size);
        cairo_move_to(cr, item.x0, item.y0);
        cairo_line_to(cr, item.x1, item.y1);
        cairo_stroke(cr);
        break;
      case FigureItem::Kind::kDot:
        cairo_arc(cr, item.x0, item.y0, item.size, 0, 2 * M_PI);
        cairo_fill(cr);
        break;
      case FigureItem::Kind::kText:
        cairo_set_font_size(cr, item.size);
        cairo_move_to(cr, item.x0, item.y0);
        cairo_show_text(cr, item.text.c_str());
        break;
    }
  }
}

// The figure's extent (the same for every space).
double picture_width(const ParameterPictureOptions& o) {
  ParameterFigureOptions fo;
  fo.size = o.size;
  return parameter_figure_extent(fo).first;
}
double picture_height(const ParameterPictureOptions& o) {
  ParameterFigureOptions fo;
  fo.size = o.size;
  return parameter_figure_extent(fo).second;
}

Status check(const ParameterPictureOptions& o, const std::string& path) {
  if (o.size < 200 || o.size > 8000) return Error{path, 0, "picture size must be 200 to 8000"};
  return Ok{};
}

}  // namespace

Status write_parameter_png(const std::string& path, const rt::Asset& asset,
                           const Parameterization& p, const ParameterPictureOptions& o) {
  if (Status s = check(o, path); !s) return s;
  return picture::write_png(path, static_cast<int>(picture_width(o)),
                            static_cast<int>(picture_height(o)),
                            [&](cairo_t* cr) { draw(cr, asset, p, o); });
}

Status write_parameter_svg(const std::string& path, const rt::Asset& asset,
                           const Parameterization& p, const ParameterPictureOptions& o) {
  if (Status s = check(o, path); !s) return s;
  return picture::write_svg(path, picture_width(o), picture_height(o),
                            [&](cairo_t* cr) { draw(cr, asset, p, o); });
}

}  // namespace fg
