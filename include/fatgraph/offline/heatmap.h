// The distance matrix as a picture (the classic motion-graph heat map):
// pixel (x, y) is the mean of D over the block of frame pairs it covers,
// coloured from dark blue-violet (similar poses, D = 0) through teal and
// green to yellow (D at or above the colour scale's top). write_picture()
// adds what a reader needs without a side file: the clips' names and
// boundaries, a time axis and the colour scale with its values.
#pragma once

#include <string>
#include <vector>

#include "fatgraph/core/error.h"
#include "fatgraph/offline/clip_label.h"
#include "fatgraph/offline/distance_matrix.h"

namespace fg {

class DistanceImage {
 public:
  // An image for an n × n matrix, at most max_size pixels on a side (frames
  // are averaged in square blocks when n is larger). Preconditions: n >= 1,
  // max_size >= 1.
  DistanceImage(int n, int max_size = 2048);

  int size() const { return size_; }
  // Accumulates a block of rows (from for_each_distance_block over the whole
  // matrix).
  void add(const DistanceBlock& block);
  // Mean D of pixel (x, y), once every row was added.
  double pixel(int x, int y) const;
  // The 99th percentile of the pixels: a colour-scale top that a few
  // far-apart outliers do not wash out.
  double robust_max() const;
  // Writes an 8-bit RGB PNG atomically (temporary file, then rename).
  // top <= 0 uses robust_max().
  Status write_png(const std::string& path, double top = 0.0) const;
  // The labelled picture: the matrix at one pixel per image pixel, the
  // clips' boundaries as white lines with their names on the left (where a
  // clip has room), a time axis in seconds of the corpus below, a colour bar
  // with its D values on the right, and a caption. ".svg" gives SVG, any
  // other name PNG; written atomically. `clips` must sum to n frames (else
  // the names and lines are left out); `fps` > 0; top <= 0 uses robust_max().
  Status write_picture(const std::string& path, const std::vector<ClipLabel>& clips, double fps,
                       double top = 0.0) const;

 private:
  int n_, size_;
  std::vector<double> sum_;
  std::vector<int> count_;
};

}  // namespace fg
