#include "fatgraph/offline/parameter_picture.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "cairo_picture.h"

namespace fg {

namespace {

constexpr double kMargin = 60.0;   // around the plot
constexpr double kCaption = 70.0;  // below it

// Plane coordinates to picture coordinates: one scale for both axes (the
// picture shows true proportions), v upwards.
struct Frame {
  double scale = 1.0, x0 = 0.0, y0 = 0.0;
  double a_mid = 0.0, b_mid = 0.0;
  double x(double a) const { return x0 + (a - a_mid) * scale; }
  double y(double b) const { return y0 - (b - b_mid) * scale; }
};

void text(cairo_t* cr, double x, double y, const std::string& s, double size = 13.0) {
  cairo_set_font_size(cr, size);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, s.c_str());
}

std::string metres(double m) {
  std::ostringstream o;
  o.precision(m < 0.1 ? 2 : 3);
  o << m << " m";
  return o.str();
}

void draw(cairo_t* cr, const rt::Asset& asset, const Parameterization& p,
          const ParameterPictureOptions& o) {
  const rt::ParameterSpace& s = p.space;
  const double side = o.size;
  const double width = side + 2 * kMargin, height = side + 2 * kMargin + kCaption;
  cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);

  Frame f;
  const double du = std::max(1e-6, static_cast<double>(s.u_max - s.u_min));
  const double dv = std::max(1e-6, static_cast<double>(s.v_max - s.v_min));
  f.scale = side / std::max(du, dv);
  f.a_mid = 0.5 * (s.u_min + s.u_max);
  f.b_mid = 0.5 * (s.v_min + s.v_max);
  f.x0 = kMargin + side / 2;
  f.y0 = kMargin + side / 2;

  // Grid: its box, and its points.
  cairo_set_line_width(cr, 1.0);
  cairo_set_source_rgb(cr, 0.75, 0.75, 0.75);
  cairo_rectangle(cr, f.x(s.u_min), f.y(s.v_max), du * f.scale, dv * f.scale);
  cairo_stroke(cr);
  const int g = s.grid;
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      const rt::PlanePoint q =
          rt::control_to_plane(s, -1.0f + 2.0f * static_cast<float>(i) / static_cast<float>(g - 1),
                               -1.0f + 2.0f * static_cast<float>(j) / static_cast<float>(g - 1));
      const bool inside = p.grid_points[static_cast<std::size_t>(j * g + i)].kind == 0;
      if (inside)
        cairo_set_source_rgb(cr, 0.35, 0.35, 0.35);
      else
        cairo_set_source_rgb(cr, 0.82, 0.82, 0.82);
      cairo_arc(cr, f.x(q.a), f.y(q.b), inside ? 1.6 : 1.2, 0, 2 * M_PI);
      cairo_fill(cr);
    }

  // Triangulation, then the hull over it.
  cairo_set_source_rgba(cr, 0.2, 0.45, 0.8, 0.35);
  cairo_set_line_width(cr, 0.7);
  for (const auto& t : p.triangles) {
    for (int k = 0; k < 3; ++k) {
      const rt::PlanePoint a =
          p.samples[static_cast<std::size_t>(t[static_cast<std::size_t>(k)])].plane;
      const rt::PlanePoint b =
          p.samples[static_cast<std::size_t>(t[static_cast<std::size_t>((k + 1) % 3)])].plane;
      cairo_move_to(cr, f.x(a.a), f.y(a.b));
      cairo_line_to(cr, f.x(b.a), f.y(b.b));
    }
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.1, 0.3, 0.65);
  cairo_set_line_width(cr, 2.0);
  for (std::size_t h = 0; h < p.hull.size(); ++h) {
    const rt::PlanePoint a = p.hull[h];
    if (h == 0)
      cairo_move_to(cr, f.x(a.a), f.y(a.b));
    else
      cairo_line_to(cr, f.x(a.a), f.y(a.b));
  }
  cairo_close_path(cr);
  cairo_stroke(cr);

  // Samples: mixes small, members' own motions (one-hot) large and numbered.
  const std::size_t members = p.samples.empty() ? 0 : p.samples[0].weights.size();
  for (std::size_t i = members; i < p.samples.size(); ++i) {
    cairo_set_source_rgb(cr, 0.2, 0.45, 0.8);
    cairo_arc(cr, f.x(p.samples[i].plane.a), f.y(p.samples[i].plane.b), 2.2, 0, 2 * M_PI);
    cairo_fill(cr);
  }
  for (std::size_t i = 0; i < members && i < p.samples.size(); ++i) {
    const double x = f.x(p.samples[i].plane.a), y = f.y(p.samples[i].plane.b);
    cairo_set_source_rgb(cr, 0.85, 0.25, 0.1);
    cairo_arc(cr, x, y, 4.5, 0, 2 * M_PI);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.5, 0.1, 0.0);
    text(cr, x + 5, y - 5, std::to_string(i), 10.0);
  }

  // Control axes from the plane's origin (the samples' mean), and labels.
  const bool upright = std::fabs(s.normal.y) < std::cos(M_PI / 4.0);
  const double ax = f.x(0.0), ay = f.y(0.0), arrow = 0.12 * side;
  cairo_set_source_rgb(cr, 0.0, 0.55, 0.2);
  cairo_set_line_width(cr, 2.5);
  cairo_move_to(cr, ax, ay);
  cairo_line_to(cr, ax + arrow, ay);
  cairo_move_to(cr, ax, ay);
  cairo_line_to(cr, ax, ay - arrow);
  cairo_stroke(cr);
  text(cr, ax + arrow + 4, ay + 4, "u (right)");
  text(cr, ax + 4, ay - arrow - 6, upright ? "v (up)" : "v (forward)");

  // Scale bar and extent.
  const double bar = picture::round_step(std::max(du, dv) / 5.0);
  const double by = kMargin + side + 22;
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 2.0);
  cairo_move_to(cr, kMargin, by);
  cairo_line_to(cr, kMargin + bar * f.scale, by);
  cairo_stroke(cr);
  text(cr, kMargin + bar * f.scale + 6, by + 4, metres(bar));

  // Caption.
  const std::string joint = asset.skeleton.names[static_cast<std::size_t>(s.joint)];
  std::ostringstream line1, line2;
  line1 << o.title << ": joint " << joint << " at reference frame " << s.time << " ("
        << s.time / asset.fps << " s" << (p.locomotion ? ", locomotion" : "") << ")";
  line2.precision(3);
  line2 << p.samples.size() << " samples (" << members << " members, numbered), "
        << p.triangles.size() << " triangles, " << g << "x" << g << " grid over " << metres(du)
        << " x " << metres(dv) << "; plane residual " << metres(s.residual) << " ("
        << 100.0 * s.residual / asset.height << "% of height)";
  cairo_set_source_rgb(cr, 0, 0, 0);
  text(cr, kMargin, by + 30, line1.str(), 14.0);
  text(cr, kMargin, by + 50, line2.str(), 12.0);
  (void)width;
  (void)height;
}

double picture_width(const ParameterPictureOptions& o) { return o.size + 2 * kMargin; }
double picture_height(const ParameterPictureOptions& o) { return o.size + 2 * kMargin + kCaption; }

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
