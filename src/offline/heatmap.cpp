#include "fatgraph/offline/heatmap.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "fatgraph/offline/png_writer.h"

namespace fg {

DistanceImage::DistanceImage(int n, int max_size)
    : n_(n),
      size_(std::min(n, max_size)),
      sum_(static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_), 0.0),
      count_(static_cast<std::size_t>(size_) * static_cast<std::size_t>(size_), 0) {}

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

}  // namespace fg
