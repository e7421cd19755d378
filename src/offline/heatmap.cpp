#include "fatgraph/offline/heatmap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "cairo_picture.h"
#include "fatgraph/core/assert.h"
#include "fatgraph/offline/png_writer.h"

namespace fg {

DistanceImage::DistanceImage(int n, int max_size)
    : n_(n),
      size_(std::min(n, max_size)),
      sum_(static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_), 0.0),
      count_(static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_), 0) {
  FG_ASSERT(n >= 1 && max_size >= 1, "DistanceImage: at least one frame and one pixel");
}

void DistanceImage::add(const DistanceBlock& block) {
  const auto px = [&](int frame) {
    return static_cast<int>(static_cast<long long>(frame) * size_ / n_);
  };
  for (int r = 0; r < block.row_count; ++r) {
    const auto y = static_cast<std::size_t>(px(block.first_row + r));
    double* sum = sum_.data() + y * static_cast<std::size_t>(size_);
    int* count = count_.data() + y * static_cast<std::size_t>(size_);
    for (int c = 0; c < block.col_count; ++c) {
      const auto x = static_cast<std::size_t>(px(block.first_col + c));
      sum[x] += block.value(r, c);
      ++count[x];
    }
  }
}

double DistanceImage::pixel(int x, int y) const {
  const auto k =
      static_cast<std::size_t>(y) * static_cast<std::size_t>(size_) + static_cast<std::size_t>(x);
  return count_[k] ? sum_[k] / count_[k] : 0.0;
}

double DistanceImage::robust_max() const {
  std::vector<double> v;
  v.reserve(sum_.size());
  for (int y = 0; y < size_; ++y)
    for (int x = 0; x < size_; ++x)
      if (std::isfinite(pixel(x, y))) v.push_back(pixel(x, y));  // NaN breaks nth_element
  if (v.empty()) return 1.0;
  const auto k = static_cast<std::size_t>(0.99 * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k] > 0.0 ? v[k] : 1.0;
}

namespace {

// Colour ramp (dark violet, blue, teal, green, yellow) at u in [0, 1].
std::array<unsigned char, 3> ramp(double u) {
  static constexpr double stops[5][3] = {{0.27, 0.00, 0.33},
                                         {0.23, 0.32, 0.55},
                                         {0.13, 0.57, 0.55},
                                         {0.37, 0.79, 0.38},
                                         {0.99, 0.91, 0.14}};
  // NaN (a distance that overflowed) must not become an index below.
  u = std::isnan(u) ? 4.0 : std::clamp(u, 0.0, 1.0) * 4.0;
  const int k = std::min(3, static_cast<int>(u));
  const double t = u - k;
  std::array<unsigned char, 3> rgb{};
  for (int c = 0; c < 3; ++c)
    rgb[static_cast<std::size_t>(c)] = static_cast<unsigned char>(
        std::lround(255.0 * (stops[k][c] + t * (stops[k + 1][c] - stops[k][c]))));
  return rgb;
}

}  // namespace

Status DistanceImage::write_png(const std::string& path, double top) const {
  if (!(top > 0.0) || !std::isfinite(top)) top = robust_max();
  if (!std::isfinite(top)) top = 1.0;
  RgbImage image(size_, size_);
  for (int y = 0; y < size_; ++y)
    for (int x = 0; x < size_; ++x) {
      const auto c = ramp(pixel(x, y) / top);
      image.fill(x, y, x + 1, y + 1, c[0], c[1], c[2]);
    }
  return fg::write_png(path, image);
}

namespace {

double colour_top(const DistanceImage& image, double top) {
  if (!(top > 0.0) || !std::isfinite(top)) top = image.robust_max();
  return std::isfinite(top) ? top : 1.0;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

}  // namespace

Status DistanceImage::write_picture(const std::string& path, const std::vector<ClipLabel>& clips,
                                    double fps, double top) const {
  if (!(fps > 0.0) || !std::isfinite(fps)) return Error{path, 0, "the frame rate must be positive"};
  top = colour_top(*this, top);
  long long total = 0;
  for (const ClipLabel& c : clips) total += c.frames;
  const bool labelled = total == n_ && !clips.empty();

  // The pixels, as a cairo image (xRGB, 4 bytes per pixel).
  const int stride = cairo_format_stride_for_width(CAIRO_FORMAT_RGB24, size_);
  std::vector<unsigned char> pixels(static_cast<std::size_t>(stride) * size_, 0);
  for (int y = 0; y < size_; ++y)
    for (int x = 0; x < size_; ++x) {
      const auto c = ramp(pixel(x, y) / top);
      unsigned char* p = pixels.data() + static_cast<std::size_t>(y) * stride + 4 * x;
      p[0] = c[2];  // little-endian xRGB: B, G, R, x
      p[1] = c[1];
      p[2] = c[0];
      p[3] = 255;
    }

  constexpr double kMargin = 12.0, kBarWidth = 18.0, kBelow = 64.0;
  // A column for the names, as wide as the widest (at most 180).
  double column = 0.0;
  {
    cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
    cairo_t* cr = cairo_create(s);
    picture::use_font(cr, 11.0);
    if (labelled)
      for (const ClipLabel& c : clips) column = std::max(column, picture::text_width(cr, c.name));
    cairo_destroy(cr);
    cairo_surface_destroy(s);
  }
  column = std::min(column + 8.0, 180.0);
  const double left = kMargin + column, top_y = kMargin;
  const double side = size_;
  const int width = static_cast<int>(left + side + 16.0 + kBarWidth + 70.0);
  const int height = static_cast<int>(top_y + side + kBelow);
  const double px_per_frame = side / n_;

  return picture::write_by_extension(path, width, height, [&](cairo_t* cr) {
    cairo_surface_t* image = cairo_image_surface_create_for_data(pixels.data(), CAIRO_FORMAT_RGB24,
                                                                 size_, size_, stride);
    cairo_set_source_surface(cr, image, left, top_y);
    cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
    cairo_paint(cr);
    cairo_surface_destroy(image);

    picture::use_font(cr, 11.0);
    if (labelled) {
      // Clip boundaries on both axes; names where the clip has 10 pixels.
      long long start = 0;
      for (const ClipLabel& c : clips) {
        const double a = static_cast<double>(start) * px_per_frame;
        const double b = static_cast<double>(start + c.frames) * px_per_frame;
        if (start > 0) {
          cairo_set_source_rgba(cr, 1, 1, 1, 0.8);
          cairo_set_line_width(cr, 1.0);
          cairo_move_to(cr, left + a, top_y);
          cairo_line_to(cr, left + a, top_y + side);
          cairo_move_to(cr, left, top_y + a);
          cairo_line_to(cr, left + side, top_y + a);
          cairo_stroke(cr);
        }
        if (b - a >= 12.0) {
          cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
          picture::text_at(cr, kMargin, top_y + (a + b) / 2 + 4.0,
                           picture::fit_text(cr, c.name, column - 8.0));
        }
        start += c.frames;
      }
    }
    // Time axis: seconds into the corpus (clips back to back).
    const double seconds = n_ / fps;
    const double step = picture::round_step(70.0 / (side / seconds));
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 1.0);
    for (double t = 0.0; t <= seconds + 1e-9; t += step) {
      const double x = left + t * fps * px_per_frame;
      cairo_move_to(cr, x + 0.5, top_y + side);
      cairo_line_to(cr, x + 0.5, top_y + side + 5.0);
      const std::string label = number(t) + " s";
      picture::text_at(cr, x - picture::text_width(cr, label) / 2, top_y + side + 17.0, label);
    }
    cairo_stroke(cr);
    // Colour bar with its values.
    const double bx = left + side + 16.0;
    for (int i = 0; i < static_cast<int>(side); ++i) {
      const auto c = ramp(1.0 - i / side);
      cairo_set_source_rgb(cr, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
      cairo_rectangle(cr, bx, top_y + i, kBarWidth, 1.0);
      cairo_fill(cr);
    }
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    for (double f : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      const double y = top_y + side * (1.0 - f);
      const std::string label = (f == 1.0 ? "\u2265 " : "") + number(f * top);
      picture::text_at(cr, bx + kBarWidth + 4.0, y + 4.0, label);
    }
    // Caption.
    picture::use_font(cr, 12.0);
    char caption[256];
    std::snprintf(caption, sizeof caption,
                  "pose distance D(i, j) between frames i (down) and j (across): %d frames "
                  "at %.4g fps in %zu clips",
                  n_, fps, clips.size());
    picture::text_at(cr, kMargin, top_y + side + 38.0, caption);
    std::snprintf(caption, sizeof caption,
                  "dark: similar poses (D = 0); yellow: D at or above %s (the 99th percentile "
                  "of the pixels)%s",
                  number(top).c_str(),
                  n_ > size_ ? "; each pixel the mean of a block of frames" : "");
    picture::text_at(cr, kMargin, top_y + side + 55.0, caption);
  });
}

}  // namespace fg
