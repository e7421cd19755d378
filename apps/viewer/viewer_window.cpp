#include "viewer_window.h"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "author_view.h"
#include "camera.h"
#include "fatgraph/core/atomic_file.h"
#include "fatgraph/offline/png_writer.h"
#include "fatgraph/runtime/parameter_space.h"
#include "param_view.h"
#include "renderer.h"

namespace fg::viewer {

int viewer_fail(const std::string& message) {
  std::cerr << "fatgraph-viewer: error: " << message << "\n";
  return 1;
}

namespace {

Status screenshot(const std::string& path, int width, int height) {
  RgbImage image(width, height);
  std::vector<unsigned char> rows(static_cast<std::size_t>(width) * height * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, rows.data());
  for (int y = 0; y < height; ++y)  // GL rows run from the bottom
    std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>((height - 1 - y) * width * 3), width * 3,
                image.rgb.begin() + static_cast<std::ptrdiff_t>(y * width * 3));
  return write_png(path, image);
}

// Author mode's state for --report: the scrubbed frame, each hub's base and
// matches (global frames), the graph's size and where each clip's timeline was drawn.
nlohmann::json author_report(const AuthorModel& m, const AuthorView& view) {
  nlohmann::json hubs = nlohmann::json::array(), rows = nlohmann::json::array();
  for (const Hub& h : m.project().graph.hubs)
    hubs.push_back({{"base", h.base}, {"matches", h.matches}});
  for (const TimelineRow& r : view.rows())
    rows.push_back(
        {{"clip", r.clip}, {"x", r.x}, {"y", r.y}, {"width", r.width}, {"height", r.height}});
  return {{"clip", m.clip()},
          {"frame", m.frame()},
          {"hubs", hubs},
          {"edges", m.project().graph.edges.size()},
          {"fat_edges", m.project().graph.fat_edges.size()},
          {"edited", m.dirty()},
          {"timeline_rows", rows}};
}

struct KeyHold {
  float left = 0.0f;  // seconds the scripted key stays down
  std::string key;
};

// The parameter pad: the current edge's grid (reachable points dark), the
// control point, drag to steer.
void parameter_pad(PlayModel& play) {
  const rt::Asset& a = play.asset();
  const rt::ParameterSpace* s = rt::find_parameter_space(a, play.character().fat_edge());
  ImGui::Text("Control (u, v) = (%.2f, %.2f)", play.control_u(), play.control_v());
  const float side = 180.0f;
  const ImVec2 p0 = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("pad", ImVec2(side, side));
  ImDrawList* dl = ImGui::GetWindowDrawList();
  dl->AddRectFilled(p0, ImVec2(p0.x + side, p0.y + side), IM_COL32(245, 245, 245, 255));
  if (s) {
    for (int j = 0; j < s->grid; ++j)
      for (int i = 0; i < s->grid; ++i) {
        const bool ok =
            a.grid_points()[static_cast<std::size_t>(s->first_point + j * s->grid + i)].kind != 1;
        const float x = p0.x + side * static_cast<float>(i) / static_cast<float>(s->grid - 1);
        const float y =
            p0.y + side * (1.0f - static_cast<float>(j) / static_cast<float>(s->grid - 1));
        dl->AddCircleFilled(ImVec2(x, y), ok ? 1.8f : 1.0f,
                            ok ? IM_COL32(70, 70, 70, 255) : IM_COL32(200, 200, 200, 255));
      }
  }
  const float cx = p0.x + side * 0.5f * (play.control_u() + 1.0f);
  const float cy = p0.y + side * (1.0f - 0.5f * (play.control_v() + 1.0f));
  dl->AddCircleFilled(ImVec2(cx, cy), 6.0f, IM_COL32(220, 60, 30, 255));
  dl->AddRect(p0, ImVec2(p0.x + side, p0.y + side), IM_COL32(120, 120, 120, 255));
  if (ImGui::IsItemActive()) {
    const ImVec2 m = ImGui::GetIO().MousePos;
    play.set_pad(2.0f * (m.x - p0.x) / side - 1.0f, 1.0f - 2.0f * (m.y - p0.y) / side);
  }
  ImGui::TextDisabled(s ? "drag: u turns / reaches sideways, v lengthens"
                        : "this edge has no 2D space");
}

// Everything the frame loop keeps from one frame to the next.
struct LoopState {
  ViewerMode mode = ViewerMode::kPlay;
  int select_tab = 2;  // frames the tab bar follows `mode` (ImGui selects a frame late)
  ParamView param_view;
  AuthorView author_view;
  OrbitCamera camera;
  std::size_t next_event = 0;
  double clock = 0.0;  // seconds of the run
  bool scripted_stick = false;
  std::vector<KeyHold> holds;
  // A scripted mouse for the panels (author mode's timelines), held
  // between events; the GLFW backend's own reading is replaced by it.
  bool scripted_mouse = false, scripted_down[2] = {false, false};
  ImVec2 scripted_pointer{0.0f, 0.0f};
  std::vector<double> frame_ms, update_ms;
  int crowd_slider = 0;
  bool pressed[10] = {};
  double prev_x = 0.0, prev_y = 0.0;
};

// The frame's camera and framebuffer, for turning pixels into rays.
struct FrameView {
  Mat4 view, projection;
  int width = 0, height = 0;
};

void apply_event(const ViewerEvent& e, LoopState& s, ViewerSession& session, const FrameView& fv,
                 std::vector<std::string>& shots) {
  PlayModel& play = session.play();
  switch (e.kind) {
    case ViewerEvent::Kind::kKey:
      if (e.text.size() == 1 && e.text[0] >= '1' && e.text[0] <= '9')
        play.press_action(e.text[0] - '1');
      else if (e.text == "C")
        play.center_control();
      else
        s.holds.push_back({0.5f, e.text});
      break;
    case ViewerEvent::Kind::kStick:
      s.scripted_stick = true;
      play.set_stick(e.a, e.b);
      break;
    case ViewerEvent::Kind::kControl:
      play.set_pad(e.a, e.b);
      break;
    case ViewerEvent::Kind::kClick:
      play.click(pixel_ray(fv.view, fv.projection, e.a, e.b, static_cast<float>(fv.width),
                           static_cast<float>(fv.height)));
      break;
    case ViewerEvent::Kind::kTarget:
      (void)play.character().set_target({e.a, e.b, e.c});
      break;
    case ViewerEvent::Kind::kAction: {
      const int k = play.asset().find_fat_edge(e.text);
      if (k >= 0) (void)play.character().queue_action(k);
      break;
    }
    case ViewerEvent::Kind::kCrowd:
      s.crowd_slider = static_cast<int>(e.a);
      play.set_crowd(s.crowd_slider);
      break;
    case ViewerEvent::Kind::kScreenshot:
      shots.push_back(e.text);
      break;
    case ViewerEvent::Kind::kMode:
      s.mode = e.mode;
      s.select_tab = 2;
      break;
    case ViewerEvent::Kind::kPointer:
      s.scripted_mouse = true;
      s.scripted_pointer = ImVec2(e.a, e.b);
      break;
    case ViewerEvent::Kind::kButton:
      s.scripted_mouse = true;
      s.scripted_down[e.text == "right" ? 1 : 0] = e.a > 0.0f;
      break;
    case ViewerEvent::Kind::kScrub:
      if (AuthorModel* author = session.author())
        author->scrub(static_cast<int>(e.a), static_cast<int>(e.b));
      break;
    case ViewerEvent::Kind::kParamEdge:
    case ViewerEvent::Kind::kParamJoint:
    case ViewerEvent::Kind::kParamTime:
    case ViewerEvent::Kind::kParamPick:
    case ViewerEvent::Kind::kParamWeights:
      apply_param_event(session.param(), e);
      break;
  }
}

// Devices: gamepad stick (dead zone) and buttons, keys, scripted key holds,
// the mouse (orbit, zoom, a click on the ground in play mode).
void read_devices(GLFWwindow* window, LoopState& s, PlayModel& play, const FrameView& fv,
                  float dt) {
  ImGuiIO& io = ImGui::GetIO();
  GLFWgamepadstate pad;
  if (!s.scripted_stick && glfwGetGamepadState(GLFW_JOYSTICK_1, &pad)) {
    const float gx = apply_dead_zone(pad.axes[GLFW_GAMEPAD_AXIS_LEFT_X]);
    const float gy = apply_dead_zone(-pad.axes[GLFW_GAMEPAD_AXIS_LEFT_Y]);
    if (gx != 0.0f || gy != 0.0f) play.set_stick(gx, gy);
    const int buttons[4] = {GLFW_GAMEPAD_BUTTON_A, GLFW_GAMEPAD_BUTTON_B, GLFW_GAMEPAD_BUTTON_X,
                            GLFW_GAMEPAD_BUTTON_Y};
    for (int b = 0; b < 4; ++b)
      if (pad.buttons[buttons[b]]) play.press_action(b);
  }
  float kx = 0.0f, ky = 0.0f;
  if (!io.WantCaptureKeyboard) {
    auto down = [&](int k) { return glfwGetKey(window, k) == GLFW_PRESS; };
    kx += (down(GLFW_KEY_D) || down(GLFW_KEY_RIGHT)) ? 1.0f : 0.0f;
    kx -= (down(GLFW_KEY_A) || down(GLFW_KEY_LEFT)) ? 1.0f : 0.0f;
    ky += (down(GLFW_KEY_W) || down(GLFW_KEY_UP)) ? 1.0f : 0.0f;
    ky -= (down(GLFW_KEY_S) || down(GLFW_KEY_DOWN)) ? 1.0f : 0.0f;
    if (down(GLFW_KEY_C)) play.center_control();
    for (int k = 0; k < 9; ++k) {
      const bool d = down(GLFW_KEY_1 + k);
      if (d && !s.pressed[k]) play.press_action(k);
      s.pressed[k] = d;
    }
  }
  for (KeyHold& h : s.holds) {
    kx += h.key == "D" || h.key == "RIGHT" ? 1.0f : h.key == "A" || h.key == "LEFT" ? -1.0f : 0.0f;
    ky += h.key == "W" || h.key == "UP" ? 1.0f : h.key == "S" || h.key == "DOWN" ? -1.0f : 0.0f;
    h.left -= dt;
  }
  std::erase_if(s.holds, [](const KeyHold& h) { return h.left <= 0.0f; });
  play.hold_keys(std::clamp(kx, -1.0f, 1.0f), std::clamp(ky, -1.0f, 1.0f), dt);
  double mx = 0.0, my = 0.0;
  glfwGetCursorPos(window, &mx, &my);
  if (!io.WantCaptureMouse) {
    if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS)
      s.camera.orbit(static_cast<float>(mx - s.prev_x) * 0.01f,
                     static_cast<float>(my - s.prev_y) * 0.01f);
    if (s.mode == ViewerMode::kPlay && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
      int ww = 0, wh = 0;
      glfwGetWindowSize(window, &ww, &wh);
      const float sx = static_cast<float>(fv.width) / static_cast<float>(std::max(1, ww));
      play.click(pixel_ray(fv.view, fv.projection, static_cast<float>(mx) * sx,
                           static_cast<float>(my) * sx, static_cast<float>(fv.width),
                           static_cast<float>(fv.height)));
    }
    if (io.MouseWheel != 0.0f) s.camera.zoom(io.MouseWheel);
  }
  s.prev_x = mx;
  s.prev_y = my;
}

// The 3D scene of the mode shown: parameterize mode's samples, author
// mode's scrubbed pose, or the character, its crowd and its target.
void draw_scene(Renderer& renderer, const LoopState& s, ViewerSession& session, bool authoring,
                const std::vector<Transform>& authored_pose) {
  const rt::Asset& asset = session.asset();
  PlayModel& play = session.play();
  if (s.mode == ViewerMode::kParameterize) {
    s.param_view.add_scene(session.param(), renderer);
  } else if (authoring) {
    renderer.add_skeleton(session.author()->skeleton(), authored_pose, {0.25f, 0.45f, 0.85f},
                          asset.height());
  } else {
    renderer.add_skeleton(asset, play.character().forward_kinematics(), {0.25f, 0.45f, 0.85f},
                          asset.height());
    if (const rt::Crowd* c = play.crowd()) {
      std::vector<Transform> world(static_cast<std::size_t>(asset.joint_count()));
      for (const rt::Character& ch : c->characters()) {
        ch.forward_kinematics(world);
        renderer.add_skeleton(asset, world, {0.55f, 0.6f, 0.65f}, asset.height());
      }
    }
    if (play.has_target()) {
      renderer.add_sphere(play.target(), 0.04f * asset.height(), {0.9f, 0.2f, 0.1f});
      renderer.add_sphere(play.target_report().expected, 0.025f * asset.height(),
                          {0.1f, 0.7f, 0.2f});
    }
  }
}

// Play mode's panel: the edge playing, the actions, the pad, foot locking,
// the crowd and the frame times.
void play_tab(LoopState& s, ViewerSession& session) {
  const rt::Asset& asset = session.asset();
  PlayModel& play = session.play();
  const rt::FatEdge& e = asset.fat_edges()[static_cast<std::size_t>(play.character().fat_edge())];
  ImGui::Text("Fat edge %d '%s' (%d members)", play.character().fat_edge(), e.name.c_str(),
              e.member_count);
  ImGui::Text("Hub %d -> hub %d, %d blended", e.from_hub, e.to_hub,
              play.character().active_members());
  ImGui::TextDisabled("%s", session.status().c_str());
  const int q = play.character().queued_action();
  ImGui::Text("Queued: %s",
              q < 0 ? "(default)" : asset.fat_edges()[static_cast<std::size_t>(q)].name.c_str());
  ImGui::Separator();
  ImGui::TextUnformatted("Actions at the next hub (keys / A B X Y):");
  const std::vector<ActionSlot> slots = play.action_slots();
  for (std::size_t k = 0; k < slots.size() && k < 9; ++k)
    if (ImGui::Button(slots[k].label.c_str())) play.press_action(static_cast<int>(k));
  ImGui::Separator();
  parameter_pad(play);
  ImGui::TextDisabled("WASD / arrows / left stick steer; C centres");
  ImGui::TextDisabled("click the ground: step there; right drag: orbit");
  if (play.has_target())
    ImGui::Text("Target %.2f m outside the reachable region", play.target_report().outside);
  ImGui::Separator();
  // Foot locking (docs/foot_locking.md): planted feet held by IK.
  if (!asset.legs().empty()) {
    bool locking = play.character().foot_locking();
    if (ImGui::Checkbox("foot locking", &locking)) play.character().set_foot_locking(locking);
    for (std::size_t l = 0; l < asset.legs().size() && l < 2; ++l) {
      if (l > 0) ImGui::SameLine();
      ImGui::Text("%s %s",
                  asset.skeleton().names[static_cast<std::size_t>(asset.legs()[l].contact)].c_str(),
                  play.character().foot_planted(static_cast<int>(l)) ? "planted" : "free");
    }
  }
  if (ImGui::SliderInt("crowd", &s.crowd_slider, 0, 5000)) play.set_crowd(s.crowd_slider);
  // Means over the last 60 frames: the whole frame, and the run-time
  // update (every character's blend, time warp, root and FK).
  auto recent = [](const std::vector<double>& v) {
    const std::size_t n = std::min<std::size_t>(v.size(), 60);
    double sum = 0.0;
    for (std::size_t k = v.size() - n; k < v.size(); ++k) sum += v[k];
    return n ? sum / static_cast<double>(n) : 0.0;
  };
  ImGui::Text("%d characters: frame %.2f ms, update %.3f ms", 1 + play.crowd_size(),
              recent(s.frame_ms), recent(s.update_ms));
}

// The panel window with one tab per mode (a mode set by --mode or a
// script selects its tab), and author mode's timelines.
void draw_panels(LoopState& s, ViewerSession& session) {
  AuthorModel* author = session.author();
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  ImGui::Begin("fatgraph", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  auto tab = [&](const char* name, ViewerMode m) {
    const bool open = ImGui::BeginTabItem(
        name, nullptr, s.select_tab > 0 && s.mode == m ? ImGuiTabItemFlags_SetSelected : 0);
    if (open && s.select_tab == 0) s.mode = m;
    return open;
  };
  if (ImGui::BeginTabBar("modes")) {
    if (tab("Play", ViewerMode::kPlay)) {
      play_tab(s, session);
      ImGui::EndTabItem();
    }
    // Author mode (author_model / author_view): projects and builds only.
    if (author && tab("Author", ViewerMode::kAuthor)) {
      s.author_view.panel(*author);
      ImGui::EndTabItem();
    }
    if (tab("Parameterize", ViewerMode::kParameterize)) {
      s.param_view.draw(session.param());
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  if (s.select_tab > 0) --s.select_tab;
  ImGui::End();
  if (s.mode == ViewerMode::kAuthor && author) s.author_view.timelines(*author);
}

// --report: frame times, the character, the mode's state and the asset.
nlohmann::json run_report(const LoopState& s, ViewerSession& session) {
  PlayModel& play = session.play();
  nlohmann::json j;
  j["frames"] = s.frame_ms.size();
  std::vector<double> sorted = s.frame_ms;
  std::sort(sorted.begin(), sorted.end());
  double sum = 0.0;
  for (double x : sorted) sum += x;
  j["frame_ms_mean"] = sorted.empty() ? 0.0 : sum / static_cast<double>(sorted.size());
  double usum = 0.0;
  for (double x : s.update_ms) usum += x;
  j["update_ms_mean"] = s.update_ms.empty() ? 0.0 : usum / static_cast<double>(s.update_ms.size());
  j["frame_ms_p95"] =
      sorted.empty()
          ? 0.0
          : sorted[static_cast<std::size_t>(0.95 * static_cast<double>(sorted.size() - 1))];
  const Vec3 r = play.character().root().translation;
  j["root"] = {r.x, r.y, r.z};
  j["heading"] = play.character().heading();
  j["total_turn"] = play.total_turn();
  j["seconds"] = s.clock;
  j["fat_edge"] = play.character().fat_edge();
  j["played"] = play.played();
  j["characters"] = 1 + play.crowd_size();
  j["mode"] = s.mode == ViewerMode::kAuthor ? "author"
              : s.mode == ViewerMode::kPlay ? "play"
                                            : "parameterize";
  if (const AuthorModel* author = session.author())
    j["author"] = author_report(*author, s.author_view);
  j["asset"] = {{"hubs", session.asset().hubs().size()},
                {"fat_edges", session.asset().fat_edges().size()},
                {"swaps", session.swaps()},
                {"compiled_revision", session.compiled_revision()},
                {"compiling", session.compiling()},
                {"status", session.status()}};
  j["control"] = {play.control_u(), play.control_v()};
  if (s.mode == ViewerMode::kParameterize) j["param"] = param_report(session.param());
  return j;
}

// The frames, until the window closes or the frames or the script end.
// Returns the exit status.
int frame_loop(GLFWwindow* window, Renderer& renderer, ViewerSession& session,
               const WindowOptions& o) {
  int status = 0;
  LoopState s;
  s.mode = o.mode;
  s.crowd_slider = o.crowd;
  if (o.crowd > 0) session.play().set_crowd(o.crowd);
  s.camera.distance = 3.5f * session.asset().height();
  const bool fixed_step = !o.script.empty() || o.frames > 0;
  auto last = std::chrono::steady_clock::now();
  // Headless with a script and no --frames: run until the script ends (the
  // frame that plays its last event), then screenshot, report and exit;
  // without this the run never ended and wrote neither.
  const bool until_script_end = !o.script_file.empty() && o.frames == 0;
  bool last_frame = false;
  for (int frame = 0;
       !last_frame && !glfwWindowShouldClose(window) && (o.frames == 0 || frame < o.frames);
       ++frame) {
    last_frame = o.frames > 0 && frame == o.frames - 1;
    const auto t0 = std::chrono::steady_clock::now();
    const float dt =
        fixed_step ? 1.0f / 60.0f : std::min(0.1f, std::chrono::duration<float>(t0 - last).count());
    last = t0;
    // The edited graph: compiled in the background once author mode is
    // left, swapped in when ready. A scripted run waits for it at the frame
    // it starts, so what it shows does not depend on the machine's speed.
    if (s.mode != ViewerMode::kAuthor) session.recompile_if_edited();
    if (fixed_step ? session.wait() : session.poll()) s.param_view = ParamView();
    glfwPollEvents();
    FrameView fv;
    glfwGetFramebufferSize(window, &fv.width, &fv.height);
    fv.view = s.camera.view();
    fv.projection = s.camera.projection(static_cast<float>(fv.width) /
                                        static_cast<float>(std::max(1, fv.height)));

    std::vector<std::string> shots;
    while (s.next_event < o.script.size() && o.script[s.next_event].time <= s.clock + 1e-9)
      apply_event(o.script[s.next_event++], s, session, fv, shots);
    if (until_script_end && s.next_event == o.script.size()) last_frame = true;

    // Author mode shows the scrubbed pose; play waits meanwhile.
    const bool authoring = s.mode == ViewerMode::kAuthor && session.author();
    read_devices(window, s, session.play(), fv, dt);

    const auto u0 = std::chrono::steady_clock::now();
    if (s.mode == ViewerMode::kParameterize)
      s.param_view.update(session.param(), dt, fixed_step);
    else if (!authoring)
      session.play().update(dt);
    s.update_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - u0).count());
    s.clock += dt;
    const std::vector<Transform> authored_pose =
        authoring ? session.author()->pose() : std::vector<Transform>{};
    const Vec3 root =
        authoring ? authored_pose[0].translation : session.play().character().root().translation;
    s.camera.follow(s.mode == ViewerMode::kParameterize
                        ? s.param_view.focus(session.param())
                        : Vec3{root.x, 0.55f * session.asset().height(), root.z},
                    dt);

    const Mat4 scene_projection = s.camera.projection(static_cast<float>(fv.width) /
                                                      static_cast<float>(std::max(1, fv.height)));
    renderer.begin(fv.width, fv.height, s.camera.view(),
                   s.mode == ViewerMode::kParameterize ? shift_image(scene_projection, 0.45f)
                                                       : scene_projection);
    draw_scene(renderer, s, session, authoring, authored_pose);
    renderer.finish(s.camera.target);

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    if (s.scripted_mouse) {
      ImGuiIO& io = ImGui::GetIO();
      io.MousePos = s.scripted_pointer;
      io.MouseDown[0] = s.scripted_down[0];
      io.MouseDown[1] = s.scripted_down[1];
    }
    ImGui::NewFrame();
    draw_panels(s, session);
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    // A screenshot that cannot be written fails the run, as --screenshot does.
    for (const std::string& shot : shots)
      if (Status st = screenshot(shot, fv.width, fv.height); !st)
        status = viewer_fail(st.error().to_string());
    if (!o.screenshot.empty() && last_frame)
      if (Status st = screenshot(o.screenshot, fv.width, fv.height); !st)
        status = viewer_fail(st.error().to_string());
    glfwSwapBuffers(window);
    s.frame_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  if (!o.report.empty()) {
    const nlohmann::json j = run_report(s, session);
    const Status st = write_file_atomically(o.report, [&](std::ostream& out) -> Status {
      out << j.dump(2) << "\n";
      if (!out) return Error{o.report, 0, "cannot write", ErrorCode::kIo};
      return Ok{};
    });
    if (!st) status = viewer_fail(st.error().to_string());
  }
  return status;
}

}  // namespace

int run_window(ViewerSession& session, const WindowOptions& options) {
  if (!glfwInit())
    return viewer_fail(
        "no display: cannot open a window (run under a desktop, or xvfb-run for "
        "headless runs; 'fatgraph synth' writes the motion without one)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window =
      glfwCreateWindow(options.width, options.height, "fatgraph viewer", nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    return viewer_fail("cannot create an OpenGL 3.3 core window");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(options.script.empty() && options.frames == 0 ? 1 : 0);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsLight();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  int status = 0;
  {
    Renderer renderer;  // its GL objects go before the context
    std::string error;
    status =
        renderer.init(error) ? frame_loop(window, renderer, session, options) : viewer_fail(error);
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}

}  // namespace fg::viewer
