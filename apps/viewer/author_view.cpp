#include "author_view.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace fg::viewer {

namespace {

// Distinct, saturated colours, so that neighbouring segments of different
// fat edges read apart (Figure 1 of the paper colours them the same way).
constexpr unsigned kPalette[][3] = {{230, 120, 30}, {40, 150, 220}, {60, 170, 70},  {200, 60, 160},
                                    {150, 110, 40}, {120, 90, 210}, {30, 170, 160}, {220, 190, 40}};
constexpr int kPaletteSize = static_cast<int>(sizeof(kPalette) / sizeof(kPalette[0]));

unsigned palette(int k) {
  const unsigned* c = kPalette[k % kPaletteSize];
  return IM_COL32(c[0], c[1], c[2], 255);
}

constexpr float kRowHeight = 22.0f;
constexpr float kMarkPickPixels = 5.0f;

}  // namespace

unsigned fat_edge_colour(int fat_edge) {
  return fat_edge < 0 ? IM_COL32(190, 190, 190, 255) : palette(fat_edge);
}

unsigned hub_colour(int hub) {
  // Dark, so that marks stand out on the segments; the scrub line is red.
  constexpr unsigned kHubs[][3] = {{20, 20, 20}, {110, 40, 170}, {20, 110, 50}, {120, 70, 20}};
  const unsigned* c = kHubs[hub % 4];
  return IM_COL32(c[0], c[1], c[2], 255);
}

void AuthorView::panel(AuthorModel& model) {
  const Project& p = model.project();
  if (!thresholds_read_) {
    pose_threshold_ = static_cast<float>(p.pose_threshold);
    edge_threshold_ = static_cast<float>(p.edge_threshold);
    thresholds_read_ = true;
  }
  ImGui::Text("%s%s", model.path().c_str(), model.dirty() ? " (edited)" : "");
  ImGui::Text("Scrub %s (clip %d frame %d)", format_frame_ref(p, model.global_frame()).c_str(),
              model.clip(), model.frame());
  ImGui::Separator();
  ImGui::SliderFloat("pose threshold", &pose_threshold_, 0.005f, 0.2f, "%.3f");
  ImGui::SliderFloat("edge threshold", &edge_threshold_, 0.005f, 0.3f, "%.3f");
  if (ImGui::Button("Rebuild")) (void)model.rebuild(pose_threshold_, edge_threshold_);
  ImGui::SameLine();
  ImGui::TextDisabled("hand edits of kept bases stay");

  ImGui::Separator();
  ImGui::Text("%zu hub(s); the selected hub's matches are edited on the timelines",
              p.graph.hubs.size());
  for (std::size_t h = 0; h < p.graph.hubs.size(); ++h) {
    const Hub& hub = p.graph.hubs[h];
    char label[160];
    std::snprintf(label, sizeof label, "hub %zu: base %s%s, %zu matches (%zu+ %zu-)", h,
                  format_frame_ref(p, hub.base).c_str(),
                  hub.user_base ? " (chosen)" : " (suggested)", hub.matches.size(),
                  hub.added.size(), hub.removed.size());
    ImGui::PushStyleColor(ImGuiCol_Text, hub_colour(static_cast<int>(h)));
    if (ImGui::Selectable(label, model.selected_hub() == static_cast<int>(h)))
      model.select_hub(static_cast<int>(h));
    ImGui::PopStyleColor();
  }
  if (const int h = model.selected_hub(); h >= 0) {
    const Hub& hub = p.graph.hubs[static_cast<std::size_t>(h)];
    std::string matches;
    for (std::size_t k = 0; k < hub.matches.size() && k < 12; ++k)
      matches += (k ? " " : "") + format_frame_ref(p, hub.matches[k]);
    if (hub.matches.size() > 12) matches += " ...";
    ImGui::TextWrapped("base pose %s, match set: %s", format_frame_ref(p, hub.base).c_str(),
                       matches.c_str());
    if (ImGui::Button("Scrub to base")) model.scrub_global(hub.base);
    ImGui::SameLine();
    if (ImGui::Button("Base here")) (void)model.set_base(model.clip(), model.frame());
    ImGui::SameLine();
    if (ImGui::Button("Remove hub")) (void)model.remove_hub();
  }
  if (ImGui::Button("New hub here")) (void)model.add_hub(model.clip(), model.frame());

  ImGui::Separator();
  const int e = model.selected_edge();
  if (e >= 0) {
    const Edge& edge = p.graph.edges[static_cast<std::size_t>(e)];
    ImGui::Text("Edge %d [%s..%s], hub %d -> %d, in fat edge %d", e,
                format_frame_ref(p, edge.first).c_str(), format_frame_ref(p, edge.end - 1).c_str(),
                edge.from, edge.to, fat_edge_of(p.graph, e));
  } else {
    ImGui::TextDisabled("click a segment to select its edge");
  }
  ImGui::Text("%zu fat edge(s); click one to move the selected edge into it:",
              p.graph.fat_edges.size());
  for (std::size_t f = 0; f < p.graph.fat_edges.size(); ++f) {
    const FatEdge& fat = p.graph.fat_edges[f];
    ImGui::PushID(static_cast<int>(f));
    const ImVec2 at = ImGui::GetCursorScreenPos();
    ImGui::GetWindowDrawList()->AddRectFilled(at, ImVec2(at.x + 14, at.y + 14),
                                              fat_edge_colour(static_cast<int>(f)));
    ImGui::Dummy(ImVec2(16, 14));
    ImGui::SameLine();
    char label[160];
    const std::string name = fat.name.empty() ? "" : " '" + fat.name + "'";
    std::snprintf(label, sizeof label, "%zu%s: hub %d -> %d, %zu edge(s)", f, name.c_str(),
                  fat.from, fat.to, fat.members.size());
    if (ImGui::Selectable(label, e >= 0 && fat_edge_of(p.graph, e) == static_cast<int>(f)) &&
        e >= 0)
      (void)model.move_edge(static_cast<int>(f));
    ImGui::PopID();
  }
  if (e >= 0 && ImGui::Button("Edge alone")) (void)model.move_edge_alone();
  if (e >= 0) {
    ImGui::SetNextItemWidth(140);
    ImGui::InputText("##name", name_.data(), name_.size());
    ImGui::SameLine();
    if (ImGui::Button("Name its fat edge"))
      (void)model.rename(fat_edge_of(p.graph, e), std::string(name_.data()));
  }

  ImGui::Separator();
  if (ImGui::Button("Save")) (void)model.save();
  ImGui::SameLine();
  ImGui::TextWrapped("%s", model.message().c_str());
}

void AuthorView::timelines(AuthorModel& model) {
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  const std::vector<ClipTimeline> lines = model.timelines();
  const float height =
      std::min(vp->WorkSize.y * 0.45f, 40.0f + static_cast<float>(lines.size()) * (kRowHeight + 8));
  ImGui::SetNextWindowPos(ImVec2(vp->WorkPos.x, vp->WorkPos.y + vp->WorkSize.y - height));
  ImGui::SetNextWindowSize(ImVec2(vp->WorkSize.x, height));
  ImGui::Begin("Timelines", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  ImDrawList* dl = ImGui::GetWindowDrawList();
  const int hub = model.selected_hub();
  rows_.clear();
  for (std::size_t c = 0; c < lines.size(); ++c) {
    const ClipTimeline& line = lines[c];
    const int clip = static_cast<int>(c);
    ImGui::PushID(clip);
    ImGui::TextUnformatted(line.name.c_str());
    ImGui::SameLine(140);
    const ImVec2 p0 = ImGui::GetCursorScreenPos();
    const float width = std::max(100.0f, ImGui::GetContentRegionAvail().x);
    ImGui::InvisibleButton("clip", ImVec2(width, kRowHeight),
                           ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
    rows_.push_back({clip, p0.x, p0.y, width, kRowHeight});
    const float per_frame = width / static_cast<float>(std::max(1, line.frames));
    auto x_of = [&](int f) { return p0.x + (static_cast<float>(f) + 0.5f) * per_frame; };
    auto frame_at = [&](float x) {
      return std::clamp(static_cast<int>(std::floor((x - p0.x) / per_frame)), 0, line.frames - 1);
    };
    dl->AddRectFilled(p0, ImVec2(p0.x + width, p0.y + kRowHeight), IM_COL32(225, 225, 225, 255));
    for (const TimelineSegment& s : line.segments) {
      const bool picked = s.edge == model.selected_edge();
      // From the first hub frame's centre to the end hub frame's (end - 1).
      dl->AddRectFilled(ImVec2(x_of(s.first), p0.y + 4),
                        ImVec2(x_of(s.end - 1), p0.y + kRowHeight - 4),
                        fat_edge_colour(s.fat_edge));
      if (picked)
        dl->AddRect(ImVec2(x_of(s.first), p0.y + 2), ImVec2(x_of(s.end - 1), p0.y + kRowHeight - 2),
                    IM_COL32(0, 0, 0, 255), 0.0f, 0, 2.0f);
    }
    for (const TimelineMark& m : line.marks) {
      const float x = x_of(m.frame);
      const float thick = m.hub == hub ? 2.5f : 1.5f;
      dl->AddLine(ImVec2(x, p0.y), ImVec2(x, p0.y + kRowHeight), hub_colour(m.hub), thick);
      if (m.base)
        dl->AddTriangleFilled(ImVec2(x - 5, p0.y), ImVec2(x + 5, p0.y), ImVec2(x, p0.y + 7),
                              hub_colour(m.hub));
    }
    if (model.clip() == clip)
      dl->AddLine(ImVec2(x_of(model.frame()), p0.y - 2),
                  ImVec2(x_of(model.frame()), p0.y + kRowHeight + 2), IM_COL32(230, 30, 30, 255),
                  2.0f);

    const float mouse_x = ImGui::GetIO().MousePos.x;
    const int under = frame_at(mouse_x);
    // The selected hub's match under the mouse, if any.
    int mark_under = -1;
    for (const TimelineMark& m : line.marks)
      if (m.hub == hub && std::fabs(x_of(m.frame) - mouse_x) <= kMarkPickPixels)
        mark_under = m.frame;
    auto edge_under = [&]() {
      for (const TimelineSegment& s : line.segments)
        // The end hub frame picks the next segment, which starts on it.
        if (under >= s.first && under < s.end - 1) return s.edge;
      return -1;
    };
    if (ImGui::IsItemActivated() && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      drag_clip_ = mark_under >= 0 ? clip : -1;
      drag_from_ = mark_under;
      model.select_edge(edge_under());
    }
    if (ImGui::IsItemActive() && ImGui::IsMouseDown(ImGuiMouseButton_Left)) {
      model.scrub(clip, under);
      if (drag_clip_ == clip)
        dl->AddLine(ImVec2(x_of(under), p0.y), ImVec2(x_of(under), p0.y + kRowHeight),
                    IM_COL32(255, 255, 255, 255), 2.0f);
    }
    if (ImGui::IsItemDeactivated() && drag_clip_ == clip) {
      if (under != drag_from_) (void)model.move_match(clip, drag_from_, under);
      drag_clip_ = drag_from_ = -1;
    }
    if (ImGui::IsItemHovered() && ImGui::IsMouseClicked(ImGuiMouseButton_Right)) {
      if (mark_under >= 0)
        (void)model.remove_match(clip, mark_under);
      else
        (void)model.add_match(clip, under);
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("frame %d%s", under,
                        mark_under >= 0 ? ": drag to move, right click to remove"
                                        : ": right click adds a match of the selected hub");
    ImGui::PopID();
  }
  ImGui::End();
}

}  // namespace fg::viewer
