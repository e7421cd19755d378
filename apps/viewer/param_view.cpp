#include "param_view.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "fatgraph/runtime/parameter_space.h"

namespace fg::viewer {

namespace {

constexpr float kFigureSide = 400.0f;  // pixels of the figure in the panel

ImU32 colour(const FigureColour& c) {
  return IM_COL32(static_cast<int>(255.0f * c.r), static_cast<int>(255.0f * c.g),
                  static_cast<int>(255.0f * c.b), static_cast<int>(255.0f * c.a));
}

std::string edge_label(const rt::Asset& a, int e) {
  const rt::FatEdge& fe = a.fat_edges()[static_cast<std::size_t>(e)];
  return std::to_string(e) + ": " + (fe.name.empty() ? "edge" : fe.name) + " (" +
         std::to_string(fe.member_count) + " members)";
}

}  // namespace

void ParamView::update(ParamModel& model, float dt, bool block) {
  if (!model.space() && !model.busy() && model.error().empty() && model.edge() >= 0) model.start();
  if (block) model.wait();
  model.update(dt);
}

void ParamView::draw(ParamModel& model) {
  const rt::Asset& a = model.asset();
  if (model.edges().empty()) {
    ImGui::TextUnformatted("No fat edge has two members: nothing to parameterize.");
    return;
  }
  // Choices: edge, joint, time; each change runs the parameterization again.
  bool changed = false;
  ImGui::PushItemWidth(260.0f);
  if (ImGui::BeginCombo("fat edge", edge_label(a, model.edge()).c_str())) {
    for (int e : model.edges())
      if (ImGui::Selectable(edge_label(a, e).c_str(), e == model.edge()))
        changed = model.set_edge(e) || changed;
    ImGui::EndCombo();
  }
  const int joint = model.chosen_joint();
  const std::string joint_name =
      joint < 0 ? "automatic" : a.skeleton().names[static_cast<std::size_t>(joint)];
  if (ImGui::BeginCombo("joint", joint_name.c_str())) {
    if (ImGui::Selectable("automatic", joint < 0)) changed = model.set_joint(-1) || changed;
    for (int j = 0; j < a.joint_count(); ++j)
      if (ImGui::Selectable(a.skeleton().names[static_cast<std::size_t>(j)].c_str(), j == joint))
        changed = model.set_joint(j) || changed;
    ImGui::EndCombo();
  }
  bool automatic_time = model.chosen_time() < 0.0;
  if (ImGui::Checkbox("automatic time", &automatic_time)) {
    const double t = model.space() ? model.space()->space.time : 0.0;
    changed = model.set_time(automatic_time ? -1.0 : t) || changed;
  }
  if (!automatic_time) {
    ImGui::SameLine();
    // Run again when the slider is let go, not at every value dragged over.
    if (!editing_time_) time_slider_ = static_cast<float>(model.chosen_time());
    ImGui::SetNextItemWidth(160.0f);
    ImGui::SliderFloat("reference frame", &time_slider_, 0.0f,
                       static_cast<float>(model.reference_frames() - 1), "%.1f");
    editing_time_ = ImGui::IsItemActive();
    if (ImGui::IsItemDeactivatedAfterEdit()) changed = model.set_time(time_slider_) || changed;
  }
  ImGui::PopItemWidth();
  if (changed) model.start();
  if (model.busy()) {
    ImGui::Text("working: sampling %d blends and correcting the grid (%.1f s) %c",
                model.options().samples, model.seconds_working(),
                "|/-\\"[static_cast<int>(4.0 * model.seconds_working()) % 4]);
  } else if (!model.error().empty()) {
    ImGui::TextColored(ImVec4(0.8f, 0.1f, 0.1f, 1.0f), "%s", model.error().c_str());
  }
  const Parameterization* p = model.space();
  if (!p) return;

  const rt::ParameterSpace& s = p->space;
  int reachable = 0;
  for (const rt::GridPoint& g : p->grid_points) reachable += g.kind != 1;
  ImGui::Text("joint %s%s at reference frame %.1f%s (%.2f s)%s",
              a.skeleton().names[static_cast<std::size_t>(s.joint)].c_str(),
              p->automatic_joint ? " (auto)" : "", static_cast<double>(s.time),
              p->automatic_time ? " (auto)" : "", s.time / a.fps(),
              p->locomotion ? ", locomotion" : "");
  ImGui::Text("%zu samples, %zu triangles, %dx%d grid (%d reachable), residual %.1f mm",
              p->samples.size(), p->triangles.size(), s.grid, s.grid, reachable,
              1000.0 * s.residual);
  figure(model);
  ImGui::SameLine();
  weights(model);
  const float h = a.height();
  if (model.has_pick())
    ImGui::Text("picked (%.2f, %.2f) m, %s: the joint lands %.1f%% of the height away",
                static_cast<double>(model.picked().a), static_cast<double>(model.picked().b),
                model.picked_reachable() ? "reachable" : "not reachable", 100.0 * model.miss() / h);
  else
    ImGui::Text(
        "weights edited: the joint lands at (%.2f, %.2f) m, %.1f%% of the height off "
        "the plane",
        static_cast<double>(model.landing_plane().a), static_cast<double>(model.landing_plane().b),
        100.0 * std::fabs(model.landing_off_plane()) / h);
  ImGui::TextDisabled("click or drag in the space: play its grid weights; sliders: edit them");
}

void ParamView::figure(ParamModel& model) {
  const Parameterization& p = *model.space();
  if (figure_installs_ != model.installs()) {
    ParameterFigureOptions o;
    o.size = 400;
    o.caption = false;
    figure_ = parameter_figure(model.asset(), p, o);
    figure_installs_ = model.installs();
  }
  const float k = kFigureSide / static_cast<float>(figure_.width);
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  const float height = k * static_cast<float>(figure_.height);
  ImGui::InvisibleButton("space", ImVec2(kFigureSide, height));
  auto at = [&](double x, double y) {
    return ImVec2(p0.x + k * static_cast<float>(x), p0.y + k * static_cast<float>(y));
  };
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, ImVec2(p0.x + kFigureSide, p0.y + height), IM_COL32(255, 255, 255, 255));
  for (const FigureItem& item : figure_.items) {
    const ImU32 c = colour(item.colour);
    switch (item.kind) {
      case FigureItem::Kind::kCell:
        dl->AddRectFilled(at(item.x0, item.y0), at(item.x1, item.y1), c);
        break;
      case FigureItem::Kind::kLine:
        dl->AddLine(at(item.x0, item.y0), at(item.x1, item.y1), c,
                    std::max(1.0f, k * static_cast<float>(item.size)));
        break;
      case FigureItem::Kind::kDot:
        dl->AddCircleFilled(at(item.x0, item.y0), std::max(1.0f, k * static_cast<float>(item.size)),
                            c, 8);
        break;
      case FigureItem::Kind::kText: {
        const float size = std::max(11.0f, k * static_cast<float>(item.size));
        const ImVec2 q = at(item.x0, item.y0);
        dl->AddText(ImGui::GetFont(), size, ImVec2(q.x, q.y - 0.8f * size), c, item.text.c_str());
        break;
      }
    }
  }
  // The picked point (red ring) and where the joint lands (green), joined.
  const FigureFrame& f = figure_.frame;
  const ImVec2 land = at(f.x(model.landing_plane().a), f.y(model.landing_plane().b));
  if (model.has_pick()) {
    const ImVec2 pick = at(f.x(model.picked().a), f.y(model.picked().b));
    dl->AddLine(pick, land, IM_COL32(30, 30, 30, 255), 1.0f);
    dl->AddCircle(pick, 7.0f, IM_COL32(220, 30, 20, 255), 16, 2.5f);
  }
  dl->AddCircleFilled(land, 4.5f, IM_COL32(20, 170, 50, 255), 12);
  dl->AddRect(p0, ImVec2(p0.x + kFigureSide, p0.y + height), IM_COL32(150, 150, 150, 255));
  if (ImGui::IsItemActive()) {
    const ImVec2 m = ImGui::GetIO().MousePos;
    const rt::PlanePoint q{static_cast<float>(f.a((m.x - p0.x) / k)),
                           static_cast<float>(f.b((m.y - p0.y) / k))};
    const rt::PlanePoint old = model.picked();
    if (!model.has_pick() || std::fabs(old.a - q.a) + std::fabs(old.b - q.b) > 1e-4f) model.pick(q);
  }
}

void ParamView::weights(ParamModel& model) {
  ImGui::BeginChild("weights", ImVec2(230.0f, kFigureSide), true);
  ImGui::TextUnformatted("weights of the members (sum 1)");
  sliders_ = model.weights();
  const float lowest =
      model.options().extrapolate ? -static_cast<float>(model.options().extrapolation_bound) : 0.0f;
  bool edited = false;
  for (std::size_t m = 0; m < sliders_.size(); ++m) {
    ImGui::SetNextItemWidth(170.0f);
    const std::string label = std::to_string(m);  // the member's number in the figure
    edited = ImGui::SliderFloat(label.c_str(), &sliders_[m], lowest, 1.0f, "%.3f") || edited;
  }
  if (edited) (void)model.set_weights(sliders_);
  ImGui::EndChild();
}

void ParamView::add_scene(ParamModel& model, Renderer& renderer) const {
  const rt::Asset& a = model.played_asset();
  if (rt::Character* c = model.character())
    renderer.add_skeleton(a, c->forward_kinematics(), {0.25f, 0.45f, 0.85f}, a.height());
  const Parameterization* p = model.space();
  if (!p) return;
  for (const ParameterSample& s : p->samples)
    renderer.add_sphere(s.position, 0.008f * a.height(), {0.45f, 0.45f, 0.5f});
  // The plane's control axes from its origin (the samples' mean), as beads:
  // u green, v dark green, a tenth of the height long.
  const rt::ParameterSpace& s = p->space;
  for (int k = 1; k <= 8; ++k) {
    const float t = 0.1f * a.height() * static_cast<float>(k) / 8.0f;
    renderer.add_sphere(s.origin + s.axis_u * t, 0.005f * a.height(), {0.0f, 0.65f, 0.25f});
    renderer.add_sphere(s.origin + s.axis_v * t, 0.005f * a.height(), {0.0f, 0.35f, 0.15f});
  }
  if (model.has_pick()) renderer.add_sphere(model.target(), 0.03f * a.height(), {0.9f, 0.2f, 0.1f});
  renderer.add_sphere(model.landing(), 0.02f * a.height(), {0.1f, 0.7f, 0.2f});
}

Vec3 ParamView::focus(const ParamModel& model) const {
  const rt::Asset& a = model.asset();
  Vec3 centre{0.0f, 0.55f * a.height(), 0.0f};
  if (const rt::Character* c = model.character()) {
    const Vec3 r = c->root().translation;
    centre = {r.x, centre.y, r.z};
  }
  if (const Parameterization* p = model.space())
    centre = {0.5f * (centre.x + p->space.origin.x), centre.y,
              0.5f * (centre.z + p->space.origin.z)};
  return centre;
}

void apply_param_event(ParamModel& model, const ViewerEvent& e) {
  const std::string where = "script line " + std::to_string(e.line) + ": ";
  switch (e.kind) {
    case ViewerEvent::Kind::kParamEdge:
      if (!model.set_edge(static_cast<int>(e.a)))
        std::cerr << where << "fat edge " << e.a << " has no parameter space\n";
      else
        model.start();
      break;
    case ViewerEvent::Kind::kParamJoint: {
      const auto j =
          e.text == "auto" ? std::optional<int>(-1) : model.asset().skeleton().find(e.text);
      if (!j || !model.set_joint(*j))
        std::cerr << where << "no joint '" << e.text << "'\n";
      else
        model.start();
      break;
    }
    case ViewerEvent::Kind::kParamTime:
      if (!model.set_time(e.a))
        std::cerr << where << "time " << e.a << " lies past the edge's end\n";
      else
        model.start();
      break;
    case ViewerEvent::Kind::kParamPick:
      model.wait();
      if (const Parameterization* p = model.space())
        model.pick(rt::control_to_plane(p->space, e.a, e.b));
      break;
    case ViewerEvent::Kind::kParamWeights:
      model.wait();
      if (!model.set_weights(e.values))
        std::cerr << where << "weights refused (one per member, not negative, a positive sum)\n";
      break;
    default:
      break;
  }
}

nlohmann::json param_report(const ParamModel& model) {
  nlohmann::json j;
  j["fat_edge"] = model.edge();
  const Parameterization* p = model.space();
  if (!p) {
    j["error"] = model.error();
    return j;
  }
  const rt::Asset& a = model.asset();
  j["joint"] = a.skeleton().names[static_cast<std::size_t>(p->space.joint)];
  j["time"] = p->space.time;
  j["samples"] = p->samples.size();
  j["triangles"] = p->triangles.size();
  j["reach_tolerance"] = model.options().reach_tolerance * a.height();  // metres
  j["weights"] = model.weights();
  const Vec3 l = model.landing();
  j["landing"] = {l.x, l.y, l.z};
  j["picked"] = model.has_pick() ? nlohmann::json{model.picked().a, model.picked().b}
                                 : nlohmann::json(nullptr);
  j["picked_reachable"] = model.picked_reachable();
  j["miss"] = model.miss();
  return j;
}

}  // namespace fg::viewer
