// The picture of a parameter space, in the manner of Shin & Oh's Figures 3
// and 4: the samples projected on the plane (the members' own motions
// marked and numbered), the Delaunay triangulation and its hull, the grid
// (points inside the hull dark, clamped ones pale), the control axes, and a
// caption naming the edge, the joint, the time, the residual and the scale.
// Drawn with cairo, as PNG or SVG, written atomically.
#pragma once

#include <string>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/parameterize.h"

namespace fg {

struct ParameterPictureOptions {
  int size = 800;     // pixels (PNG) or points (SVG) of the plot's side, >= 200
  std::string title;  // first caption line, e.g. "fat edge 0 'walk'"
};

Status write_parameter_png(const std::string& path, const rt::Asset& asset,
                           const Parameterization& p, const ParameterPictureOptions& options = {});
Status write_parameter_svg(const std::string& path, const rt::Asset& asset,
                           const Parameterization& p, const ParameterPictureOptions& options = {});

}  // namespace fg
