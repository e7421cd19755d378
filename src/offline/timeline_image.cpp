#include "fatgraph/offline/timeline_image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cairo_picture.h"

namespace fg {

namespace {

// Distinct, colour-blind-friendlier hues (Okabe-Ito first, then more).
constexpr std::array<std::array<unsigned char, 3>, 12> kPalette{{{230, 159, 0},
                                                                 {86, 180, 233},
                                                                 {0, 158, 115},
                                                                 {240, 228, 66},
                                                                 {0, 114, 178},
                                                                 {213, 94, 0},
                                                                 {204, 121, 167},
                                                                 {120, 94, 240},
                                                                 {100, 143, 255},
                                                                 {254, 97, 0},
                                                                 {153, 153, 51},
                                                                 {136, 34, 85}}};
constexpr std::array<unsigned char, 3> kSingleGrey{150, 150, 150};
constexpr std::array<unsigned char, 3> kNoEdgeGrey{225, 225, 225};

constexpr double kMargin = 12.0;
constexpr double kNameFont = 12.0, kAxisFont = 11.0, kLegendFont = 12.0;
constexpr double kLegendRow = 18.0;

std::string seconds_label(double t, double step) {
  char buf[64];
  if (t < 60.0 || std::fmod(step, 60.0) != 0.0) {
    if (step < 1.0)
      std::snprintf(buf, sizeof buf, "%.1f s", t);
    else
      std::snprintf(buf, sizeof buf, "%.0f s", t);
  } else {
    std::snprintf(buf, sizeof buf, "%.0f min", t / 60.0);
  }
  return buf;
}

std::string seconds_range(double a, double b) {
  char buf[64];
  if (std::fabs(a - b) < 0.05)
    std::snprintf(buf, sizeof buf, "%.1f s", a);
  else
    std::snprintf(buf, sizeof buf, "%.1f\u2013%.1f s", a, b);
  return buf;
}

void set_colour(cairo_t* cr, const std::array<unsigned char, 3>& c) {
  cairo_set_source_rgb(cr, c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
}

bool options_ok(const TimelineOptions& o) {
  return o.width >= 320 && o.width <= 16384 && o.bar_height >= 2 && o.bar_height <= 200 &&
         o.spacing >= 0 && o.spacing <= 200 && o.fps > 0.0 && std::isfinite(o.fps);
}

// The layout needs text widths; a scratch context measures them with the
// font the drawing uses.
struct Measure {
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 1, 1);
  cairo_t* cr = cairo_create(surface);
  ~Measure() {
    cairo_destroy(cr);
    cairo_surface_destroy(surface);
  }
};

}  // namespace

std::array<unsigned char, 3> fat_edge_colour(const FatGraph& graph, int k) {
  if (graph.fat_edges[static_cast<std::size_t>(k)].members.size() < 2) return kSingleGrey;
  // Blendable fat edges take palette colours in order.
  int rank = 0;
  for (int i = 0; i < k; ++i)
    rank += graph.fat_edges[static_cast<std::size_t>(i)].members.size() >= 2 ? 1 : 0;
  return kPalette[static_cast<std::size_t>(rank) % kPalette.size()];
}

std::array<unsigned char, 3> hub_colour(int h) {
  constexpr std::array<std::array<unsigned char, 3>, 6> hubs{
      {{0, 0, 0}, {200, 0, 0}, {0, 90, 200}, {0, 140, 0}, {140, 0, 160}, {120, 70, 0}}};
  return hubs[static_cast<std::size_t>(h) % hubs.size()];
}

TimelineLayout layout_timeline(const std::vector<ClipLabel>& clips, const FatGraph& g,
                               const TimelineOptions& o) {
  Measure m;
  TimelineLayout l;
  l.width = o.width;
  const int n = static_cast<int>(clips.size());
  std::vector<int> first(static_cast<std::size_t>(n) + 1, 0);
  int longest = 1;
  for (int c = 0; c < n; ++c) {
    first[static_cast<std::size_t>(c) + 1] =
        first[static_cast<std::size_t>(c)] + clips[static_cast<std::size_t>(c)].frames;
    longest = std::max(longest, clips[static_cast<std::size_t>(c)].frames);
  }

  // Clip names in a column at most a quarter of the picture wide.
  picture::use_font(m.cr, kNameFont);
  double name_width = 0.0;
  for (const ClipLabel& c : clips)
    name_width = std::max(name_width, picture::text_width(m.cr, c.name));
  const double column = std::min(name_width + 10.0, 0.25 * o.width);
  for (const ClipLabel& c : clips)
    l.names.push_back(picture::fit_text(m.cr, c.name, column - 10.0));
  l.plot_left = kMargin + column;
  l.plot_right = o.width - kMargin;
  l.px_per_frame = (l.plot_right - l.plot_left) / longest;

  const double row = o.bar_height + o.spacing + 6.0;  // ticks stick out 3 above and below
  for (int c = 0; c < n; ++c) l.bar_top.push_back(kMargin + 3.0 + c * row);
  l.axis_y = kMargin + std::max(1, n) * row;

  // Ticks at a round number of seconds, at least 70 pixels apart.
  const double seconds = longest / o.fps;
  const double step = picture::round_step(70.0 / l.px_per_frame / o.fps);
  for (double t = 0.0; t <= seconds + 1e-9; t += step)
    l.ticks.push_back({l.plot_left + t * o.fps * l.px_per_frame, seconds_label(t, step)});

  // Legend: hubs, then the blendable fat edges, then one entry for the
  // fat edges of a single segment and one for frames in no edge.
  auto clip_of = [&](int frame) {
    const auto it = std::upper_bound(first.begin(), first.end(), frame);
    return std::clamp(static_cast<int>(it - first.begin()) - 1, 0, std::max(0, n - 1));
  };
  std::vector<TimelineLayout::LegendEntry> entries;
  for (std::size_t h = 0; h < g.hubs.size(); ++h) {
    const int base = g.hubs[h].base;
    const int c = clip_of(base);
    std::string where = n ? clips[static_cast<std::size_t>(c)].name + ":" +
                                std::to_string(base - first[static_cast<std::size_t>(c)])
                          : std::to_string(base);
    entries.push_back({hub_colour(static_cast<int>(h)), true, 0, 0,
                       "hub " + std::to_string(h) + ": base " + where + ", " +
                           std::to_string(g.hubs[h].matches.size()) + " matches"});
  }
  int singles = 0;
  for (std::size_t k = 0; k < g.fat_edges.size(); ++k) {
    const FatEdge& fe = g.fat_edges[k];
    if (fe.members.size() < 2) {
      ++singles;
      continue;
    }
    int shortest = 1 << 30, longest_edge = 0;
    for (int e : fe.members) {
      const Edge& edge = g.edges[static_cast<std::size_t>(e)];
      // Frame steps from the first frame to the last (end - 1): the duration.
      shortest = std::min(shortest, edge.end - 1 - edge.first);
      longest_edge = std::max(longest_edge, edge.end - 1 - edge.first);
    }
    entries.push_back({fat_edge_colour(g, static_cast<int>(k)), false, 0, 0,
                       "fat edge " + std::to_string(k) +
                           (fe.name.empty() ? "" : " '" + fe.name + "'") + ": hub " +
                           std::to_string(fe.from) + " \u2192 hub " + std::to_string(fe.to) + ", " +
                           std::to_string(fe.members.size()) + " segments of " +
                           seconds_range(shortest / o.fps, longest_edge / o.fps)});
  }
  if (singles)
    entries.push_back({kSingleGrey, false, 0, 0,
                       std::to_string(singles) + (singles == 1 ? " fat edge" : " fat edges") +
                           " of one segment"});
  entries.push_back({kNoEdgeGrey, false, 0, 0, "in no edge"});

  // Entries in columns as wide as the widest entry, filled row by row.
  picture::use_font(m.cr, kLegendFont);
  double entry_width = 0.0;
  const double max_text = o.width - 2 * kMargin - 30.0;
  for (auto& e : entries) {
    e.text = picture::fit_text(m.cr, e.text, max_text);
    entry_width = std::max(entry_width, picture::text_width(m.cr, e.text) + 40.0);
  }
  const int per_row =
      std::max(1, static_cast<int>((o.width - 2 * kMargin) / std::max(1.0, entry_width)));
  const double legend_top = l.axis_y + 40.0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    entries[i].x =
        kMargin + static_cast<double>(i % static_cast<std::size_t>(per_row)) * entry_width;
    entries[i].y =
        legend_top + static_cast<double>(i / static_cast<std::size_t>(per_row)) * kLegendRow;
  }
  l.legend = std::move(entries);
  const double rows = std::ceil(static_cast<double>(l.legend.size()) / per_row);
  l.height = static_cast<int>(std::ceil(legend_top + rows * kLegendRow + kMargin));
  return l;
}

Status write_timeline(const std::string& path, const std::vector<ClipLabel>& clips,
                      const FatGraph& g, const TimelineOptions& o) {
  if (!options_ok(o))
    return Error{path, 0,
                 "timeline options out of range (width 320..16384, bar height 2..200, "
                 "spacing 0..200, fps > 0)"};
  const TimelineLayout l = layout_timeline(clips, g, o);
  const int n = static_cast<int>(clips.size());
  std::vector<int> first(static_cast<std::size_t>(n) + 1, 0);
  for (int c = 0; c < n; ++c)
    first[static_cast<std::size_t>(c) + 1] =
        first[static_cast<std::size_t>(c)] + clips[static_cast<std::size_t>(c)].frames;
  const double bar = o.bar_height;
  auto x_of = [&](int local) { return l.plot_left + local * l.px_per_frame; };

  return picture::write_by_extension(path, l.width, l.height, [&](cairo_t* cr) {
    // Names, and the bars in the grey of frames in no edge.
    picture::use_font(cr, kNameFont);
    for (int c = 0; c < n; ++c) {
      const double top = l.bar_top[static_cast<std::size_t>(c)];
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      picture::text_at(cr, kMargin, top + bar / 2 + kNameFont * 0.35,
                       l.names[static_cast<std::size_t>(c)]);
      set_colour(cr, kNoEdgeGrey);
      cairo_rectangle(cr, x_of(0), top, clips[static_cast<std::size_t>(c)].frames * l.px_per_frame,
                      bar);
      cairo_fill(cr);
    }
    // Segments, coloured by fat edge (a segment's frames [first, end)).
    for (std::size_t k = 0; k < g.fat_edges.size(); ++k) {
      set_colour(cr, fat_edge_colour(g, static_cast<int>(k)));
      for (int e : g.fat_edges[k].members) {
        const Edge& edge = g.edges[static_cast<std::size_t>(e)];
        if (edge.clip < 0 || edge.clip >= n) continue;
        const int base = first[static_cast<std::size_t>(edge.clip)];
        const double x0 = x_of(edge.first - base), x1 = x_of(edge.end - base);
        cairo_rectangle(cr, x0, l.bar_top[static_cast<std::size_t>(edge.clip)],
                        std::max(1.0, x1 - x0), bar);
      }
      cairo_fill(cr);
    }
    // Hub frames: ticks that stick out above and below the bar; the base
    // frame's tick is wider.
    for (std::size_t h = 0; h < g.hubs.size(); ++h) {
      set_colour(cr, hub_colour(static_cast<int>(h)));
      for (int mf : g.hubs[h].matches) {
        const auto it = std::upper_bound(first.begin(), first.end(), mf);
        const int c = static_cast<int>(it - first.begin()) - 1;
        if (c < 0 || c >= n) continue;
        const double half = mf == g.hubs[h].base ? 2.0 : 1.0;
        cairo_rectangle(cr, x_of(mf - first[static_cast<std::size_t>(c)]) - half,
                        l.bar_top[static_cast<std::size_t>(c)] - 3.0, 2 * half, bar + 6.0);
      }
      cairo_fill(cr);
    }
    // The time axis, in seconds from each clip's start.
    cairo_set_source_rgb(cr, 0.2, 0.2, 0.2);
    cairo_set_line_width(cr, 1.0);
    cairo_move_to(cr, l.plot_left, l.axis_y + 0.5);
    cairo_line_to(cr, l.plot_right, l.axis_y + 0.5);
    picture::use_font(cr, kAxisFont);
    for (const auto& t : l.ticks) {
      cairo_move_to(cr, t.x + 0.5, l.axis_y);
      cairo_line_to(cr, t.x + 0.5, l.axis_y + 5.0);
      picture::text_at(cr, t.x - picture::text_width(cr, t.label) / 2, l.axis_y + 17.0, t.label);
    }
    cairo_stroke(cr);
    picture::text_at(cr, kMargin, l.axis_y + 17.0, "time");
    // Legend.
    picture::use_font(cr, kLegendFont);
    for (const auto& e : l.legend) {
      set_colour(cr, e.colour);
      if (e.hub)
        cairo_rectangle(cr, e.x + 8.0, e.y - 11.0, 3.0, 14.0);
      else
        cairo_rectangle(cr, e.x, e.y - 9.0, 20.0, 10.0);
      cairo_fill(cr);
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
      picture::text_at(cr, e.x + 28.0, e.y, e.text);
    }
  });
}

}  // namespace fg
