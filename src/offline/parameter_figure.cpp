#include "fatgraph/offline/parameter_figure.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>

namespace fg {

namespace {

constexpr double kMargin = 60.0;   // around the plot
constexpr double kCaption = 70.0;  // below it

std::string metres(double m) {
  std::ostringstream o;
  o.precision(m < 0.1 ? 2 : 3);
  o << m << " m";
  return o.str();
}

// A round length near a fifth of `span` for the scale bar.
double round_length(double span) {
  const double target = span / 5.0;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double f : {1.0, 2.0, 5.0, 10.0})
    if (f * p >= target) return f * p;
  return 10.0 * p;
}

// Whether q lies inside the counter-clockwise convex hull.
bool inside_hull(const std::vector<rt::PlanePoint>& hull, rt::PlanePoint q) {
  if (hull.size() < 3) return false;
  for (std::size_t k = 0; k < hull.size(); ++k) {
    const rt::PlanePoint a = hull[k], b = hull[(k + 1) % hull.size()];
    if ((b.a - a.a) * (q.b - a.b) - (b.b - a.b) * (q.a - a.a) < 0.0f) return false;
  }
  return true;
}

struct Builder {
  std::vector<FigureItem>& items;
  void cell(double x0, double y0, double x1, double y1, FigureColour c) {
    items.push_back({FigureItem::Kind::kCell, x0, y0, x1, y1, 0.0, c, {}});
  }
  void line(double x0, double y0, double x1, double y1, double width, FigureColour c) {
    items.push_back({FigureItem::Kind::kLine, x0, y0, x1, y1, width, c, {}});
  }
  void dot(double x, double y, double radius, FigureColour c) {
    items.push_back({FigureItem::Kind::kDot, x, y, 0.0, 0.0, radius, c, {}});
  }
  void text(double x, double y, std::string s, double size = 13.0, FigureColour c = {}) {
    items.push_back({FigureItem::Kind::kText, x, y, 0.0, 0.0, size, c, std::move(s)});
  }
};

}  // namespace

CellKind cell_kind(const Parameterization& p, int i, int j) {
  const int g = p.space.grid;
  bool reachable = true, extrapolated = false;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      const int kind = p.grid_points[static_cast<std::size_t>((j + dj) * g + i + di)].kind;
      reachable = reachable && kind != 1;
      extrapolated = extrapolated || kind == 2;
    }
  if (reachable) return extrapolated ? CellKind::kExtrapolated : CellKind::kReachable;
  const float u = -1.0f + 2.0f * (static_cast<float>(i) + 0.5f) / static_cast<float>(g - 1);
  const float v = -1.0f + 2.0f * (static_cast<float>(j) + 0.5f) / static_cast<float>(g - 1);
  return inside_hull(p.hull, rt::control_to_plane(p.space, u, v)) ? CellKind::kBlended
                                                                  : CellKind::kOutside;
}

std::pair<double, double> parameter_figure_extent(const ParameterFigureOptions& o) {
  const double side = std::max(200, o.size);
  return {side + 2 * kMargin, side + 2 * kMargin + (o.caption ? kCaption : 0.0)};
}

ParameterFigure parameter_figure(const rt::Asset& asset, const Parameterization& p,
                                 const ParameterFigureOptions& o) {
  const rt::ParameterSpace& s = p.space;
  const double side = std::max(200, o.size);
  ParameterFigure fig;
  std::tie(fig.width, fig.height) = parameter_figure_extent(o);
  Builder b{fig.items};

  FigureFrame& f = fig.frame;
  const double du = std::max(1e-6, static_cast<double>(s.u_max - s.u_min));
  const double dv = std::max(1e-6, static_cast<double>(s.v_max - s.v_min));
  f.scale = side / std::max(du, dv);
  f.a_mid = 0.5 * (s.u_min + s.u_max);
  f.b_mid = 0.5 * (s.v_min + s.v_max);
  f.x0 = kMargin + side / 2;
  f.y0 = kMargin + side / 2;

  // Cells by what their corners' blends do, then the grid's box and points
  // (reachable ones dark).
  const int g = s.grid;
  auto grid_plane = [&](int i, int j) {
    return rt::control_to_plane(s, -1.0f + 2.0f * static_cast<float>(i) / static_cast<float>(g - 1),
                                -1.0f + 2.0f * static_cast<float>(j) / static_cast<float>(g - 1));
  };
  for (int j = 0; j + 1 < g; ++j)
    for (int i = 0; i + 1 < g; ++i) {
      const CellKind k = cell_kind(p, i, j);
      if (k == CellKind::kOutside) continue;
      const FigureColour c = k == CellKind::kReachable      ? FigureColour{0.80f, 0.93f, 0.80f}
                             : k == CellKind::kExtrapolated ? FigureColour{0.98f, 0.86f, 0.68f}
                                                            : FigureColour{0.93f, 0.93f, 0.93f};
      const rt::PlanePoint lo = grid_plane(i, j), hi = grid_plane(i + 1, j + 1);
      b.cell(f.x(lo.a), f.y(hi.b), f.x(hi.a), f.y(lo.b), c);
    }
  const FigureColour box{0.75f, 0.75f, 0.75f};
  const double bx0 = f.x(s.u_min), bx1 = f.x(s.u_max), by0 = f.y(s.v_max), by1 = f.y(s.v_min);
  b.line(bx0, by0, bx1, by0, 1.0, box);
  b.line(bx1, by0, bx1, by1, 1.0, box);
  b.line(bx1, by1, bx0, by1, 1.0, box);
  b.line(bx0, by1, bx0, by0, 1.0, box);
  for (int j = 0; j < g; ++j)
    for (int i = 0; i < g; ++i) {
      const rt::PlanePoint q = grid_plane(i, j);
      const bool reachable = p.grid_points[static_cast<std::size_t>(j * g + i)].kind != 1;
      b.dot(f.x(q.a), f.y(q.b), reachable ? 1.6 : 1.2,
            reachable ? FigureColour{0.35f, 0.35f, 0.35f} : FigureColour{0.82f, 0.82f, 0.82f});
    }

  // Triangulation, then the hull over it.
  const FigureColour edge{0.2f, 0.45f, 0.8f, 0.35f};
  for (const auto& t : p.triangles)
    for (std::size_t k = 0; k < 3; ++k) {
      const rt::PlanePoint u = p.samples[static_cast<std::size_t>(t[k])].plane;
      const rt::PlanePoint v = p.samples[static_cast<std::size_t>(t[(k + 1) % 3])].plane;
      b.line(f.x(u.a), f.y(u.b), f.x(v.a), f.y(v.b), 0.7, edge);
    }
  for (std::size_t h = 0; h < p.hull.size(); ++h) {
    const rt::PlanePoint u = p.hull[h], v = p.hull[(h + 1) % p.hull.size()];
    b.line(f.x(u.a), f.y(u.b), f.x(v.a), f.y(v.b), 2.0, {0.1f, 0.3f, 0.65f});
  }

  // Samples: mixes small, the members' own motions (one-hot) large and numbered.
  const std::size_t members = p.samples.empty() ? 0 : p.samples[0].weights.size();
  for (std::size_t i = members; i < p.samples.size(); ++i)
    b.dot(f.x(p.samples[i].plane.a), f.y(p.samples[i].plane.b), 2.2, {0.2f, 0.45f, 0.8f});
  for (std::size_t i = 0; i < members && i < p.samples.size(); ++i) {
    const double x = f.x(p.samples[i].plane.a), y = f.y(p.samples[i].plane.b);
    b.dot(x, y, 4.5, {0.85f, 0.25f, 0.1f});
    b.text(x + 5, y - 5, std::to_string(i), 10.0, {0.5f, 0.1f, 0.0f});
  }

  // Control axes from the plane's origin (the samples' mean), and labels.
  const bool upright = std::fabs(s.normal.y) < std::cos(M_PI / 4.0);
  const double ax = f.x(0.0), ay = f.y(0.0), arrow = 0.12 * side;
  const FigureColour green{0.0f, 0.55f, 0.2f};
  b.line(ax, ay, ax + arrow, ay, 2.5, green);
  b.line(ax, ay, ax, ay - arrow, 2.5, green);
  b.text(ax + arrow + 4, ay + 4, "u (right)");
  b.text(ax + 4, ay - arrow - 6, upright ? "v (up)" : "v (forward)");

  // Scale bar.
  const double bar = round_length(std::max(du, dv));
  const double bar_y = kMargin + side + 22;
  b.line(kMargin, bar_y, kMargin + bar * f.scale, bar_y, 2.0, {});
  b.text(kMargin + bar * f.scale + 6, bar_y + 4, metres(bar));
  if (!o.caption) return fig;

  const std::string joint = asset.skeleton().names[static_cast<std::size_t>(s.joint)];
  std::ostringstream line1, line2;
  line1 << o.title << ": joint " << joint << " at reference frame " << s.time << " ("
        << s.time / asset.fps() << " s" << (p.locomotion ? ", locomotion" : "") << ")";
  line2.precision(3);
  line2 << p.samples.size() << " samples (" << members << " members, numbered), "
        << p.triangles.size() << " triangles, " << g << "x" << g << " grid over " << metres(du)
        << " x " << metres(dv) << "; plane residual " << metres(s.residual) << " ("
        << 100.0 * s.residual / asset.height() << "% of height)";
  b.text(kMargin, bar_y + 30, line1.str(), 14.0);
  b.text(kMargin, bar_y + 50, line2.str(), 12.0);
  b.text(kMargin, bar_y + 66,
         "cells: green reachable, orange extrapolated, grey blended but missing; outside the "
         "hull blank",
         11.0, {0.3f, 0.3f, 0.3f});
  return fig;
}

}  // namespace fg
