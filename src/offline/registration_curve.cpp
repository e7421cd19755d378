#include "fatgraph/offline/registration_curve.h"

#include <algorithm>
#include <cmath>

namespace fg {

std::vector<float> fit_registration_curve(const TimeMap& map, int ref_frames, int member_frames,
                                          double ratio, double fps,
                                          const RegistrationCurveOptions& options) {
  const int n = ref_frames;
  const double last = member_frames - 1;
  const double mean = last / (n - 1);
  // The DTW map sampled at the reference's frames, as a departure from the
  // straight line (0 at both ends).
  std::vector<double> departure(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    const double f = std::clamp(map(r / ratio) * ratio, 0.0, last);
    departure[static_cast<std::size_t>(r)] = f - mean * r;
  }
  departure.front() = departure.back() = 0.0;
  // Gaussian smoothing with odd reflection at both ends, which keeps the
  // ends at 0 (the map still runs from 0 to the last frame).
  const double sigma = options.smoothing_s * fps;
  std::vector<double> smooth = departure;
  if (sigma > 0.25 && n > 2) {
    const int reach = static_cast<int>(std::ceil(3.0 * sigma));
    auto at = [&](int i) -> double {
      // Reflect about 0 and about n - 1 with a change of sign, as often as
      // a wide kernel on a short segment needs.
      double sign = 1.0;
      for (int guard = 0; guard < 64 && (i < 0 || i > n - 1); ++guard) {
        if (i < 0)
          i = -i;
        else
          i = 2 * (n - 1) - i;
        sign = -sign;
      }
      return sign * departure[static_cast<std::size_t>(std::clamp(i, 0, n - 1))];
    };
    for (int r = 1; r + 1 < n; ++r) {
      double sum = 0.0, weight = 0.0;
      for (int k = -reach; k <= reach; ++k) {
        const double w = std::exp(-0.5 * (k * k) / (sigma * sigma));
        sum += w * at(r + k);
        weight += w;
      }
      smooth[static_cast<std::size_t>(r)] = sum / weight;
    }
  }
  // Slopes: the smoothed map's, each scaled by one common factor and
  // clamped to the limits, the factor found by bisection so that they add
  // up to the member's length (the sum grows with the factor, from
  // last / limit to last × limit, so it is reached).
  const double limit = std::max(1.0, options.slope_limit);
  const double lo = mean / limit, hi = mean * limit;
  std::vector<double> raw(static_cast<std::size_t>(n - 1));
  for (int r = 0; r + 1 < n; ++r)
    raw[static_cast<std::size_t>(r)] =
        std::max(1e-3 * mean, mean + smooth[static_cast<std::size_t>(r + 1)] -
                                  smooth[static_cast<std::size_t>(r)]);
  auto total = [&](double scale) {
    double sum = 0.0;
    for (double s : raw) sum += std::clamp(s * scale, lo, hi);
    return sum;
  };
  double a_log = std::log(1e-6), b_log = std::log(1e6);
  for (int it = 0; it < 100; ++it) {
    const double m = 0.5 * (a_log + b_log);
    (total(std::exp(m)) < last ? a_log : b_log) = m;
  }
  const double scale = std::exp(0.5 * (a_log + b_log));
  std::vector<double> slope(raw.size());
  for (std::size_t r = 0; r < raw.size(); ++r) slope[r] = std::clamp(raw[r] * scale, lo, hi);
  std::vector<float> out(static_cast<std::size_t>(n));
  double f = 0.0;
  out[0] = 0.0f;
  for (int r = 1; r < n; ++r) {
    f += slope[static_cast<std::size_t>(r - 1)];
    out[static_cast<std::size_t>(r)] = static_cast<float>(std::min(f, last));
  }
  out.back() = static_cast<float>(last);
  // Float rounding must not make two entries equal (validate_asset wants a
  // strictly increasing map); the slopes are at least lo, far above it.
  for (std::size_t r = 1; r < out.size(); ++r)
    if (!(out[r] > out[r - 1])) out[r] = std::nextafter(out[r - 1], 1e30f);
  out.back() = static_cast<float>(last);
  return out;
}

}  // namespace fg
