// fatgraph-viewer: play a compiled fat graph live (play mode), steering a
// character with a gamepad's left stick, the keyboard or the mouse on the
// parameter pad, choosing actions at hubs by key, and clicking targets; a
// crowd mode; parameterize mode (a fat edge's 2D space drawn, points picked
// and weights edited, played live); a scripted headless mode for tests
// (--script, --frames, --screenshot, --report, --mode). The logic is in
// play_model / param_model / camera / viewer_script, the GL in renderer,
// parameterize mode's panel in param_view.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "author_model.h"
#include "author_view.h"
#include "camera.h"
#include "fatgraph/core/atomic_file.h"
#include "fatgraph/core/output_guard.h"
#include "fatgraph/io/motion_files.h"
#include "fatgraph/offline/compile.h"
#include "fatgraph/offline/png_writer.h"
#include "fatgraph/offline/project.h"
#include "fatgraph/runtime/asset_file.h"
#include "fatgraph/runtime/parameter_space.h"
#include "param_model.h"
#include "param_view.h"
#include "play_model.h"
#include "renderer.h"
#include "viewer_script.h"
#include "viewer_session.h"

namespace {

using namespace fg;
using namespace fg::viewer;

int fail(const std::string& m) {
  std::cerr << "fatgraph-viewer: error: " << m << "\n";
  return 1;
}

// A usage error, as `fatgraph` reports one: one line and exit status 2.
int usage_error(const std::string& m) {
  fail(m);
  return 2;
}

// Scripts are small; a cap keeps --script /dev/zero or a huge file from
// taking all memory (read_regular_file also refuses FIFOs and folders).
constexpr std::uint64_t kMaxScriptBytes = 64u << 20;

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
            a.grid_points[static_cast<std::size_t>(s->first_point + j * s->grid + i)].kind != 1;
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fatgraph-viewer: play a fat graph live"};
  std::vector<std::string> files;
  std::string script_file, shot, report_file, mode_name = "play", project_output,
                                              profile_name = "general";
  int frames = 0, width = 1280, height = 720, crowd = 0;
  app.add_option("inputs", files,
                 "A compiled asset (.fg), a project (.fgproj), or motion files and folders of "
                 "them (.bvh, .amc) to build as `fatgraph build` does")
      ->required();
  app.add_option("-o,--output", project_output,
                 "For motion files: the project file author mode saves to (default: edits are "
                 "not saved)");
  app.add_option("--profile", profile_name,
                 "For motion files: the build's settings, general or kicks (as `fatgraph build`)")
      ->check(CLI::IsMember({"general", "kicks"}));
  app.add_option("--script", script_file, "Timed input events (see viewer_script.h)");
  app.add_option("--frames", frames,
                 "Draw this many frames, then exit (fixed 1/60 s steps). With --script and no "
                 "--frames the run ends with the frame that plays the script's last event")
      ->check(CLI::Range(1, 10000000));
  app.add_option("--screenshot", shot, "PNG of the last frame (of --frames or of the script)");
  app.add_option("--report", report_file, "JSON at exit: frames, frame times, the character");
  app.add_option("--width", width, "Window width (default 1280)")->check(CLI::Range(320, 8192));
  app.add_option("--height", height, "Window height (default 720)")->check(CLI::Range(240, 8192));
  app.add_option("--crowd", crowd, "Crowd characters at the start")->check(CLI::Range(0, 20000));
  app.add_option("--mode", mode_name, "The mode tab at the start: play, author or parameterize")
      ->check(CLI::IsMember({"play", "author", "parameterize"}));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; a usage error exits 2, as fatgraph's do.
    return app.exit(e) == 0 ? 0 : 2;
  }
  ViewerMode mode = parse_viewer_mode(mode_name).value_or(ViewerMode::kPlay);

  // What the run reads, which nothing it writes may replace (the output
  // guard of every fatgraph command, core/output_guard.h).
  std::vector<std::string> inputs = expand_motion_inputs(files);
  inputs.push_back(script_file);
  auto refuse_outputs = [&](const std::vector<ViewerEvent>& events) -> std::optional<int> {
    for (const auto& [option, out] :
         {std::pair{"--report", &report_file}, std::pair{"--screenshot", &shot},
          std::pair{"--output", &project_output}})
      if (Status s = check_output_is_no_input(*out, inputs); !s)
        return usage_error(s.error().to_string() + " (option " + option + ")");
    for (const ViewerEvent& e : events)
      if (e.kind == ViewerEvent::Kind::kScreenshot)
        if (Status s = check_output_is_no_input(e.text, inputs); !s)
          return usage_error(script_file + ":" + std::to_string(e.line) + ": " +
                             s.error().to_string());
    return std::nullopt;
  };
  if (auto refused = refuse_outputs({})) return *refused;

  std::vector<ViewerEvent> script;
  if (!script_file.empty()) {
    auto text = read_regular_file(script_file, kMaxScriptBytes);
    if (!text) return fail(text.error().to_string());
    auto parsed = parse_viewer_script(*text, script_file);
    if (!parsed) return fail(parsed.error().to_string());
    script = std::move(*parsed);
  }
  if (auto refused = refuse_outputs(script)) return *refused;
  const bool built = !files.empty() && !files[0].ends_with(".fg") && !files[0].ends_with(".fgproj");
  if (!built && !project_output.empty())
    return usage_error("--output is for motion files (a build); " + files[0] + " is not one");
  if (!built && profile_name != "general")
    return usage_error("--profile is for motion files (a build); " + files[0] + " is not one");
  if (built)
    std::cerr << "fatgraph-viewer: building the graph of " << files.size() << " input(s)\n";
  SessionInputs session_inputs;
  session_inputs.files = files;
  session_inputs.profile = parse_build_profile(profile_name).value_or(BuildProfile::kGeneral);
  session_inputs.project_output = project_output;
  auto opened_session = ViewerSession::open(session_inputs);
  if (!opened_session) return fail(opened_session.error().to_string());
  ViewerSession& session = **opened_session;
  // Every action the script names, before the window opens (synth refuses
  // them the same way).
  for (const ViewerEvent& e : script)
    if (e.kind == ViewerEvent::Kind::kAction && session.asset().find_fat_edge(e.text) < 0)
      return fail(script_file + ":" + std::to_string(e.line) + ": no fat edge named '" +
                  e.text.substr(0, 60) + "' (give a name or an index 0.." +
                  std::to_string(session.asset().fat_edges.size() - 1) + ")");
  // Author mode: a project or a build, with its clips and pose features.
  AuthorModel* author = session.author();
  if (author) {
    // The project's clips are inputs too.
    const Project& project = author->project();
    inputs.push_back(project.skeleton);
    for (const ProjectClip& c : project.clips) {
      inputs.push_back(c.path);
      inputs.push_back(c.asf);
    }
    if (auto refused = refuse_outputs(script)) return *refused;
  } else if (mode == ViewerMode::kAuthor) {
    return fail(files[0] +
                ": author mode needs a project (.fgproj) or motion files, not a compiled asset");
  }
  AuthorView author_view;

  if (!glfwInit())
    return fail(
        "no display: cannot open a window (run under a desktop, or xvfb-run for "
        "headless runs; 'fatgraph synth' writes the motion without one)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  GLFWwindow* window = glfwCreateWindow(width, height, "fatgraph viewer", nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    return fail("cannot create an OpenGL 3.3 core window");
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(script.empty() && frames == 0 ? 1 : 0);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsLight();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  int status = 0;
  {
    Renderer renderer;
    std::string error;
    if (!renderer.init(error)) {
      status = fail(error);
    } else {
      if (crowd > 0) session.play().set_crowd(crowd);
      int select_tab = 2;  // frames the tab bar follows `mode` (ImGui selects a frame late)
      ParamView param_view;
      OrbitCamera camera;
      camera.distance = 3.5f * session.asset().height;
      const bool fixed_step = !script.empty() || frames > 0;
      std::size_t next_event = 0;
      double clock = 0.0;
      float stick_x = 0.0f, stick_y = 0.0f;
      bool scripted_stick = false;
      std::vector<KeyHold> holds;
      // A scripted mouse for the panels (author mode's timelines), held
      // between events; the GLFW backend's own reading is replaced by it.
      bool scripted_mouse = false, scripted_down[2] = {false, false};
      ImVec2 scripted_pointer(0.0f, 0.0f);
      std::vector<double> frame_ms, update_ms;
      int crowd_slider = crowd;
      auto last = std::chrono::steady_clock::now();
      bool pressed[10] = {};
      double prev_x = 0.0, prev_y = 0.0;
      // Headless with a script and no --frames: run until the script ends
      // (the frame that plays its last event), then screenshot, report and
      // exit; without this the run never ended and wrote neither.
      const bool until_script_end = !script_file.empty() && frames == 0;
      bool last_frame = false;
      for (int frame = 0;
           !last_frame && !glfwWindowShouldClose(window) && (frames == 0 || frame < frames);
           ++frame) {
        last_frame = frames > 0 && frame == frames - 1;
        const auto t0 = std::chrono::steady_clock::now();
        float dt = fixed_step ? 1.0f / 60.0f
                              : std::min(0.1f, std::chrono::duration<float>(t0 - last).count());
        last = t0;
        // The edited graph: compiled in the background once author mode is
        // left, swapped in when ready. A scripted run waits for it at the
        // frame it starts, so what it shows does not depend on the
        // machine's speed.
        if (mode != ViewerMode::kAuthor) session.recompile_if_edited();
        if (fixed_step ? session.wait() : session.poll()) param_view = ParamView();
        PlayModel& play = session.play();
        ParamModel& param = session.param();
        const rt::Asset* asset = &session.asset();
        glfwPollEvents();
        int fw = 0, fh = 0;
        glfwGetFramebufferSize(window, &fw, &fh);
        const Mat4 view = camera.view();
        const Mat4 projection =
            camera.projection(static_cast<float>(fw) / static_cast<float>(std::max(1, fh)));

        // Scripted events due now.
        std::vector<std::string> shots;
        while (next_event < script.size() && script[next_event].time <= clock + 1e-9) {
          const ViewerEvent& e = script[next_event++];
          switch (e.kind) {
            case ViewerEvent::Kind::kKey:
              if (e.text.size() == 1 && e.text[0] >= '1' && e.text[0] <= '9')
                play.press_action(e.text[0] - '1');
              else if (e.text == "C")
                play.center_control();
              else
                holds.push_back({0.5f, e.text});
              break;
            case ViewerEvent::Kind::kStick:
              stick_x = e.a;
              stick_y = e.b;
              scripted_stick = true;
              play.set_stick(stick_x, stick_y);
              break;
            case ViewerEvent::Kind::kControl:
              play.set_pad(e.a, e.b);
              break;
            case ViewerEvent::Kind::kClick:
              play.click(pixel_ray(view, projection, e.a, e.b, static_cast<float>(fw),
                                   static_cast<float>(fh)));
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
              crowd_slider = static_cast<int>(e.a);
              play.set_crowd(crowd_slider);
              break;
            case ViewerEvent::Kind::kScreenshot:
              shots.push_back(e.text);
              break;
            case ViewerEvent::Kind::kMode:
              mode = e.mode;
              select_tab = 2;
              break;
            case ViewerEvent::Kind::kPointer:
              scripted_mouse = true;
              scripted_pointer = ImVec2(e.a, e.b);
              break;
            case ViewerEvent::Kind::kButton:
              scripted_mouse = true;
              scripted_down[e.text == "right" ? 1 : 0] = e.a > 0.0f;
              break;
            case ViewerEvent::Kind::kScrub:
              if (author) author->scrub(static_cast<int>(e.a), static_cast<int>(e.b));
              break;
            case ViewerEvent::Kind::kParamEdge:
            case ViewerEvent::Kind::kParamJoint:
            case ViewerEvent::Kind::kParamTime:
            case ViewerEvent::Kind::kParamPick:
            case ViewerEvent::Kind::kParamWeights:
              apply_param_event(param, e);
              break;
          }
        }

        if (until_script_end && next_event == script.size()) last_frame = true;

        // Author mode shows the scrubbed pose; play waits meanwhile.
        const bool authoring = mode == ViewerMode::kAuthor && author;

        // Devices: gamepad stick (dead zone), keys, mouse.
        ImGuiIO& io = ImGui::GetIO();
        GLFWgamepadstate pad;
        if (!scripted_stick && glfwGetGamepadState(GLFW_JOYSTICK_1, &pad)) {
          const float gx = apply_dead_zone(pad.axes[GLFW_GAMEPAD_AXIS_LEFT_X]);
          const float gy = apply_dead_zone(-pad.axes[GLFW_GAMEPAD_AXIS_LEFT_Y]);
          if (gx != 0.0f || gy != 0.0f) play.set_stick(gx, gy);
          const int buttons[4] = {GLFW_GAMEPAD_BUTTON_A, GLFW_GAMEPAD_BUTTON_B,
                                  GLFW_GAMEPAD_BUTTON_X, GLFW_GAMEPAD_BUTTON_Y};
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
            if (d && !pressed[k]) play.press_action(k);
            pressed[k] = d;
          }
        }
        for (KeyHold& h : holds) {
          kx += h.key == "D" || h.key == "RIGHT"  ? 1.0f
                : h.key == "A" || h.key == "LEFT" ? -1.0f
                                                  : 0.0f;
          ky += h.key == "W" || h.key == "UP"     ? 1.0f
                : h.key == "S" || h.key == "DOWN" ? -1.0f
                                                  : 0.0f;
          h.left -= dt;
        }
        std::erase_if(holds, [](const KeyHold& h) { return h.left <= 0.0f; });
        play.hold_keys(std::clamp(kx, -1.0f, 1.0f), std::clamp(ky, -1.0f, 1.0f), dt);
        double mx = 0.0, my = 0.0;
        glfwGetCursorPos(window, &mx, &my);
        if (!io.WantCaptureMouse) {
          if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS)
            camera.orbit(static_cast<float>(mx - prev_x) * 0.01f,
                         static_cast<float>(my - prev_y) * 0.01f);
          if (mode == ViewerMode::kPlay && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
            int ww = 0, wh = 0;
            glfwGetWindowSize(window, &ww, &wh);
            const float sx = static_cast<float>(fw) / static_cast<float>(std::max(1, ww));
            play.click(pixel_ray(view, projection, static_cast<float>(mx) * sx,
                                 static_cast<float>(my) * sx, static_cast<float>(fw),
                                 static_cast<float>(fh)));
          }
          if (io.MouseWheel != 0.0f) camera.zoom(io.MouseWheel);
        }
        prev_x = mx;
        prev_y = my;

        const auto u0 = std::chrono::steady_clock::now();
        if (mode == ViewerMode::kParameterize)
          param_view.update(param, dt, fixed_step);
        else if (!authoring)
          play.update(dt);
        update_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - u0)
                .count());
        clock += dt;
        const std::vector<Transform> authored_pose =
            authoring ? author->pose() : std::vector<Transform>{};
        const Vec3 root =
            authoring ? authored_pose[0].translation : play.character().root().translation;
        camera.follow(mode == ViewerMode::kParameterize
                          ? param_view.focus(param)
                          : Vec3{root.x, 0.55f * asset->height, root.z},
                      dt);

        // Draw.
        const Mat4 scene_projection =
            camera.projection(static_cast<float>(fw) / static_cast<float>(std::max(1, fh)));
        renderer.begin(fw, fh, camera.view(),
                       mode == ViewerMode::kParameterize ? shift_image(scene_projection, 0.45f)
                                                         : scene_projection);
        if (mode == ViewerMode::kParameterize) {
          param_view.add_scene(param, renderer);
        } else if (authoring) {
          renderer.add_skeleton(author->skeleton(), authored_pose, {0.25f, 0.45f, 0.85f},
                                asset->height);
        } else {
          renderer.add_skeleton(*asset, play.character().forward_kinematics(),
                                {0.25f, 0.45f, 0.85f}, asset->height);
          if (const rt::Crowd* c = play.crowd()) {
            std::vector<Transform> world(static_cast<std::size_t>(asset->joint_count()));
            for (const rt::Character& ch : c->characters()) {
              ch.forward_kinematics(world);
              renderer.add_skeleton(*asset, world, {0.55f, 0.6f, 0.65f}, asset->height);
            }
          }
          if (play.has_target()) {
            renderer.add_sphere(play.target(), 0.04f * asset->height, {0.9f, 0.2f, 0.1f});
            renderer.add_sphere(play.target_report().expected, 0.025f * asset->height,
                                {0.1f, 0.7f, 0.2f});
          }
        }
        renderer.finish(camera.target);

        ImGui_ImplOpenGL3_NewFrame();
        ImGui_ImplGlfw_NewFrame();
        if (scripted_mouse) {
          io.MousePos = scripted_pointer;
          io.MouseDown[0] = scripted_down[0];
          io.MouseDown[1] = scripted_down[1];
        }
        ImGui::NewFrame();
        ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
        ImGui::Begin("fatgraph", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
        // The mode tabs; a mode set by --mode or a script selects its tab.
        auto tab = [&](const char* name, ViewerMode m) {
          const bool open = ImGui::BeginTabItem(
              name, nullptr, select_tab > 0 && mode == m ? ImGuiTabItemFlags_SetSelected : 0);
          if (open && select_tab == 0) mode = m;
          return open;
        };
        if (ImGui::BeginTabBar("modes")) {
          if (tab("Play", ViewerMode::kPlay)) {
            const rt::FatEdge& e =
                asset->fat_edges[static_cast<std::size_t>(play.character().fat_edge())];
            ImGui::Text("Fat edge %d '%s' (%d members)", play.character().fat_edge(),
                        e.name.c_str(), e.member_count);
            ImGui::Text("Hub %d -> hub %d, %d blended", e.from_hub, e.to_hub,
                        play.character().active_members());
            ImGui::TextDisabled("%s", session.status().c_str());
            const int q = play.character().queued_action();
            ImGui::Text(
                "Queued: %s",
                q < 0 ? "(default)" : asset->fat_edges[static_cast<std::size_t>(q)].name.c_str());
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
              ImGui::Text("Target %.2f m outside the reachable region",
                          play.target_report().outside);
            ImGui::Separator();
            // Foot locking (docs/foot_locking.md): planted feet held by IK.
            if (!asset->legs.empty()) {
              bool locking = play.character().foot_locking();
              if (ImGui::Checkbox("foot locking", &locking))
                play.character().set_foot_locking(locking);
              for (std::size_t l = 0; l < asset->legs.size() && l < 2; ++l) {
                if (l > 0) ImGui::SameLine();
                ImGui::Text(
                    "%s %s",
                    asset->skeleton.names[static_cast<std::size_t>(asset->legs[l].contact)].c_str(),
                    play.character().foot_planted(static_cast<int>(l)) ? "planted" : "free");
              }
            }
            if (ImGui::SliderInt("crowd", &crowd_slider, 0, 5000)) play.set_crowd(crowd_slider);
            // Means over the last 60 frames: the whole frame, and the run-time
            // update (every character's blend, time warp, root and FK).
            auto recent = [](const std::vector<double>& v) {
              const std::size_t n = std::min<std::size_t>(v.size(), 60);
              double sum = 0.0;
              for (std::size_t k = v.size() - n; k < v.size(); ++k) sum += v[k];
              return n ? sum / static_cast<double>(n) : 0.0;
            };
            ImGui::Text("%d characters: frame %.2f ms, update %.3f ms", 1 + play.crowd_size(),
                        recent(frame_ms), recent(update_ms));
            ImGui::EndTabItem();
          }
          // Author mode (author_model / author_view): projects only.
          if (author && tab("Author", ViewerMode::kAuthor)) {
            author_view.panel(*author);
            ImGui::EndTabItem();
          }
          if (tab("Parameterize", ViewerMode::kParameterize)) {
            param_view.draw(param);
            ImGui::EndTabItem();
          }
          ImGui::EndTabBar();
        }
        if (select_tab > 0) --select_tab;
        ImGui::End();
        if (mode == ViewerMode::kAuthor && author) author_view.timelines(*author);
        ImGui::Render();
        ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
        // A screenshot that cannot be written fails the run, as --screenshot does.
        for (const std::string& s : shots)
          if (Status st = screenshot(s, fw, fh); !st) status = fail(st.error().to_string());
        if (!shot.empty() && last_frame)
          if (Status st = screenshot(shot, fw, fh); !st) status = fail(st.error().to_string());
        glfwSwapBuffers(window);
        frame_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
      }
      if (!report_file.empty()) {
        PlayModel& play = session.play();
        ParamModel& param = session.param();
        nlohmann::json j;
        j["frames"] = frame_ms.size();
        std::vector<double> sorted = frame_ms;
        std::sort(sorted.begin(), sorted.end());
        double sum = 0.0;
        for (double x : sorted) sum += x;
        j["frame_ms_mean"] = sorted.empty() ? 0.0 : sum / static_cast<double>(sorted.size());
        double usum = 0.0;
        for (double x : update_ms) usum += x;
        j["update_ms_mean"] =
            update_ms.empty() ? 0.0 : usum / static_cast<double>(update_ms.size());
        j["frame_ms_p95"] =
            sorted.empty()
                ? 0.0
                : sorted[static_cast<std::size_t>(0.95 * static_cast<double>(sorted.size() - 1))];
        const Vec3 r = play.character().root().translation;
        j["root"] = {r.x, r.y, r.z};
        j["heading"] = play.character().heading();
        j["total_turn"] = play.total_turn();
        j["seconds"] = clock;
        j["fat_edge"] = play.character().fat_edge();
        j["played"] = play.played();
        j["characters"] = 1 + play.crowd_size();
        j["mode"] = mode == ViewerMode::kAuthor ? "author"
                    : mode == ViewerMode::kPlay ? "play"
                                                : "parameterize";
        if (author) j["author"] = author_report(*author, author_view);
        j["asset"] = {{"hubs", session.asset().hubs.size()},
                      {"fat_edges", session.asset().fat_edges.size()},
                      {"swaps", session.swaps()},
                      {"compiled_revision", session.compiled_revision()},
                      {"compiling", session.compiling()},
                      {"status", session.status()}};
        j["control"] = {play.control_u(), play.control_v()};
        if (mode == ViewerMode::kParameterize) j["param"] = param_report(param);
        const Status st = write_file_atomically(report_file, [&](std::ostream& out) -> Status {
          out << j.dump(2) << "\n";
          if (!out) return Error{report_file, 0, "cannot write", ErrorCode::kIo};
          return Ok{};
        });
        if (!st) status = fail(st.error().to_string());
      }
    }
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return status;
}
