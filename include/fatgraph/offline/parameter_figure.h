// The geometry of a parameter space's picture (Shin & Oh's Figures 3 and 4),
// apart from what draws it: an ordered list of dots, lines, filled cells and
// labels in picture units (y down), and the mapping between plane
// coordinates and the picture. parameter_picture.h renders it with cairo;
// the viewer's parameterize mode with ImGui.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "fatgraph/offline/parameterize.h"

namespace fg {

struct FigureColour {
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 1.0f;
};

struct FigureItem {
  enum class Kind {
    kCell,  // filled rectangle (x0, y0)-(x1, y1)
    kLine,  // from (x0, y0) to (x1, y1), `size` wide
    kDot,   // disc at (x0, y0) of radius `size`
    kText,  // `text` with its baseline starting at (x0, y0), `size` high
  };
  Kind kind = Kind::kDot;
  double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
  double size = 1.0;
  FigureColour colour;
  std::string text;
};

// Plane coordinates (a, b) to picture coordinates and back: one scale for
// both axes (true proportions), b upwards.
struct FigureFrame {
  double scale = 1.0, x0 = 0.0, y0 = 0.0, a_mid = 0.0, b_mid = 0.0;
  double x(double a) const { return x0 + (a - a_mid) * scale; }
  double y(double b) const { return y0 - (b - b_mid) * scale; }
  double a(double x) const { return a_mid + (x - x0) / scale; }
  double b(double y) const { return b_mid - (y - y0) / scale; }
};

// How a grid cell's blends behave (its four corner grid points decide).
enum class CellKind {
  kOutside,       // outside the samples' hull, not reachable
  kBlended,       // inside the hull, but some corner's blend lands elsewhere
  kReachable,     // all four corners reach their points with convex blends
  kExtrapolated,  // all four reach, some corner by extrapolation (negative weights)
};
// Cell (i, j), 0 <= i, j < grid - 1, between grid points i..i+1 and j..j+1.
CellKind cell_kind(const Parameterization& p, int i, int j);

struct ParameterFigure {
  double width = 0.0, height = 0.0;  // the whole picture, caption included
  FigureFrame frame;
  std::vector<FigureItem> items;  // in drawing order
};

struct ParameterFigureOptions {
  int size = 800;     // the plot's side (picture units), >= 200
  std::string title;  // first caption line, e.g. "fat edge 0 'walk'"
  bool caption = true;
};

// The picture's width and height for these options (any space).
std::pair<double, double> parameter_figure_extent(const ParameterFigureOptions& options);

ParameterFigure parameter_figure(const rt::Asset& asset, const Parameterization& p,
                                 const ParameterFigureOptions& options = {});

}  // namespace fg
