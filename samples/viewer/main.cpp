// romface_viewer: a sample host of the romface runtime. Loads a glTF head, a profile, a mapping
// and a take (TRC, C3D or baked), solves every frame through the public C API and draws the posed
// face (two side by side to compare methods) with the markers beside it. Interactive with a
// Dear ImGui panel, or headless to PNG (--screenshot, --frames), from a take or a live stream.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <glm/gtc/quaternion.hpp>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <romface/romface.h>

#include "animation_sampler.h"
#include "contact_sheet.h"
#include "gltf_model.h"
#include "mapping_tuner.h"
#include "offscreen_target.h"
#include "orbit_camera.h"
#include "png_writer.h"
#include "runtime_host.h"
#include "runtime_skeleton.h"
#include "scene.h"
#include "viewer_options.h"
#include "viewer_ui.h"

namespace {

using namespace romface_viewer;
using namespace romface_gltf;

int fail(const std::string& message) {
  std::fprintf(stderr, "romface_viewer: %s\n", message.c_str());
  return 1;
}

void print_glfw_error(int code, const char* description) {
  std::fprintf(stderr, "romface_viewer: GLFW error %d: %s\n", code, description);
}

bool apply_test_pose(const GltfModel& model, const std::vector<TestPoseRotation>& rotations,
                     std::vector<LocalTransform>& pose, std::string& error) {
  for (const TestPoseRotation& rotation : rotations) {
    const int joint = model.find_joint(rotation.joint);
    if (joint < 0) {
      error = "--test-pose: joint \"" + rotation.joint + "\" is not in the skin of " +
              model.source_path;
      return false;
    }
    LocalTransform& local = pose[static_cast<size_t>(joint)];
    local.rotation = local.rotation *
                     glm::angleAxis(glm::radians(rotation.degrees), glm::vec3(1.0f, 0.0f, 0.0f));
  }
  return true;
}

// Everything one run shows: the model, the runtime host (when a take or stream is given) and
// the scene. Without a host the face shows the rest pose or the model's own animation.
struct Viewer {
  const ViewerOptions* options = nullptr;
  GltfModel model;
  std::unique_ptr<RuntimeHost> host;
  Scene scene;
  OrbitCamera camera;
  UiState ui;
  int animation = -1;
  std::vector<MarkerRegion> regions;  // per rig marker
  OverlayPlacement face_placement, beside_placement;
  std::string placed_mapping;  // the mapping text face_placement was made from
  MappingTuner tuner;
  bool tuning = false;
  std::vector<LocalTransform> locals;

  bool load(const ViewerOptions& viewer_options, std::string& error) {
    options = &viewer_options;
    if (!load_gltf_model(options->model_path, model, error)) return false;
    if (!scene.create(model, error)) return false;
    if (!options->animation.empty()) {
      animation = find_animation(model, options->animation);
      if (animation < 0) {
        error = "--animation: \"" + options->animation + "\" is not an animation of " +
                options->model_path + " (it has " + std::to_string(model.animations.size()) + ")";
        return false;
      }
    }
    // Check the test pose before any window opens.
    locals = model.rest_pose();
    if (!apply_test_pose(model, options->test_pose, locals, error)) return false;
    ui.compare = !options->compare_method.empty();
    ui.overlay = options->markers;
    if (options->hosts_runtime()) {
      host = std::make_unique<RuntimeHost>(model);
      std::string warning;
      if (!host->open(*options, warning, error)) return false;
      if (!warning.empty()) std::fprintf(stderr, "romface_viewer: warning: %s\n", warning.c_str());
      for (size_t marker = 0; marker < host->driver().marker_count(); ++marker)
        regions.push_back(marker_region(romface_rig_marker_name(host->driver().rig(), marker)));
      beside_placement = fit_overlay(host->rest_markers().data(), host->driver().marker_count(),
                                     scene.head_min(), scene.head_max());
      if (!place_markers(host->driver().mapping_text(), error)) return false;
      ui.overlay_beside = options->markers_beside;
      tuning = tuner.open(*host, options->mapping_path, options->profile_path, error);
      if (!tuning) return false;
      if (!options->tune_bone.empty()) {
        ui.tune_entry = tuner.entry_of_bone(options->tune_bone);
        if (ui.tune_entry == SIZE_MAX) {
          std::vector<std::string> bones;
          for (size_t entry = 0; entry < tuner.entry_count(); ++entry)
            bones.push_back(tuner.entry_bone(entry));
          std::vector<const char*> names;
          for (const std::string& bone : bones) names.push_back(bone.c_str());
          const int32_t close =
              romface_suggest_name(options->tune_bone.c_str(), names.data(), names.size());
          error = "--tune: \"" + options->tune_bone + "\" is not a bone of " +
                  options->mapping_path +
                  (close >= 0 ? " (did you mean \"" + bones[size_t(close)] + "\"?)" : "");
          return false;
        }
        ui.tune_open = true;
      }
    }
    return true;
  }

  // The markers on the face and the lines to their bones, from the mapping the rig solves with
  // (again after a reload or an edit: its capture_to_model or drives may have changed).
  bool place_markers(const std::string& mapping_text, std::string& error) {
    MappingOverlay overlay;
    std::string why;
    if (!read_mapping_overlay(mapping_text, overlay, why)) {
      error = options->mapping_path + ": " + why;
      return false;
    }
    face_placement =
        place_on_face(model.mesh, host->rest_markers().data(), host->driver().marker_count(),
                      overlay, romface_profile_metres_per_unit(host->driver().profile()));
    std::vector<std::pair<size_t, int>> drives;
    for (const MappingOverlay::Drive& drive : overlay.drives) {
      const int marker = romface_rig_marker_index(host->driver().rig(), drive.marker.c_str());
      const int joint = model.find_joint(drive.bone);
      if (marker >= 0 && joint >= 0) drives.push_back({static_cast<size_t>(marker), joint});
    }
    scene.set_overlay_drives(drives);
    placed_mapping = mapping_text;
    return true;
  }

  // Poses the scene from the host's last solve (or the rest pose / animation at `time`).
  bool update_scene(float time, std::string& error) {
    const size_t faces = host && ui.compare ? 2 : 1;
    scene.set_face_count(faces);
    for (size_t face = 0; face < faces; ++face) {
      if (host) {
        const Face& solved = host->driver().face(face);
        from_romface_pose(solved.poses.data(), solved.poses.size(), locals);
        scene.set_highlight(face, solved.clamped);
      } else {
        locals = model.rest_pose();
        if (animation >= 0)
          sample_animation(model, model.animations[static_cast<size_t>(animation)], time, locals);
      }
      if (!apply_test_pose(model, options->test_pose, locals, error)) return false;
      scene.poser(face).pose(locals.data(), locals.size());
    }
    scene.set_selected_joint(tuning && ui.tune_entry < tuner.entry_count()
                                 ? model.find_joint(tuner.entry_bone(ui.tune_entry))
                                 : -1);
    if (host && host->driver().mapping_text() != placed_mapping &&
        !place_markers(host->driver().mapping_text(), error))
      return false;
    if (host) {
      scene.set_overlay_placement(ui.overlay_beside ? beside_placement : face_placement);
      scene.set_overlay(ui.overlay, host->prepared_markers(), host->rest_markers(), regions);
    }
    return true;
  }

  float animation_duration() const {
    return animation < 0 ? 0.0f : model.animations[static_cast<size_t>(animation)].duration;
  }

  void frame_camera(int width, int height) {
    glm::vec3 low, high;
    scene.bounds(low, high);
    const float yaw = camera.yaw_degrees(), pitch = camera.pitch_degrees();
    camera.frame(low, high, static_cast<float>(width) / static_cast<float>(height));
    camera.set_angles(yaw, pitch);
  }

  void print_faces() const {
    if (!host) return;
    std::printf("romface_viewer: %s\n", host->source().description().c_str());
    if (ui.compare)
      std::printf("romface_viewer: left face: %s, right face: %s\n",
                  method_label(host->driver().face(0).method),
                  method_label(host->driver().face(1).method));
    else std::printf("romface_viewer: method %s\n", method_label(host->driver().face(0).method));
    std::fflush(stdout);  // a live source's address (with port 0: its port) for whoever waits
  }

  void print_solve_times() const {
    if (!host) return;
    const Face& face = host->driver().face(0);
    if (face.solves == 0) return;
    std::printf("romface_viewer: solved %zu frames, %.0f ns per frame per face on average\n",
                face.solves, face.total_solve_nanoseconds / static_cast<double>(face.solves));
  }
};

void face_label_anchors(const Viewer& viewer, int window_width, int window_height,
                        glm::vec2 anchors[2]);

// Headless labels, drawn with ImGui into the offscreen image: the method name above each face
// (with --compare) and the take time in the lower left corner.
class HeadlessLabels {
 public:
  bool create(int width, int height) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
    io.FontGlobalScale = std::max(1.0f, static_cast<float>(height) / 480.0f);
    created_ = ImGui_ImplOpenGL3_Init("#version 330 core");
    return created_;
  }
  ~HeadlessLabels() {
    if (!created_) return;
    ImGui_ImplOpenGL3_Shutdown();
    ImGui::DestroyContext();
  }
  void draw(const Viewer& viewer, int width, int height) {
    ImGui_ImplOpenGL3_NewFrame();
    ImGuiIO& io = ImGui::GetIO();
    io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
    io.DeltaTime = 1.0f / 60.0f;
    ImGui::NewFrame();
    ImDrawList* draw_list = ImGui::GetForegroundDrawList();
    if (viewer.host && viewer.ui.compare) {
      glm::vec2 anchors[2];
      face_label_anchors(viewer, width, height, anchors);
      draw_face_labels(*viewer.host, viewer.ui, anchors, 2);
    }
    if (viewer.host && !viewer.host->live()) {
      char text[160];
      const size_t frame = viewer.host->shown_frame();
      const std::string take =
          viewer.options->also_takes.empty()
              ? std::string()
              : std::filesystem::path(viewer.host->take_path()).stem().string() + "  ";
      std::snprintf(text, sizeof text, "%s%.2f s  frame %zu", take.c_str(),
                    viewer.host->source().frame_time(frame), frame);
      const ImVec2 size = ImGui::CalcTextSize(text);
      const ImVec2 at(8.0f, static_cast<float>(height) - size.y - 8.0f);
      draw_list->AddText(ImVec2(at.x + 1.0f, at.y + 1.0f), IM_COL32(0, 0, 0, 200), text);
      draw_list->AddText(at, IM_COL32(255, 255, 255, 255), text);
    }
    ImGui::Render();
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  }

 private:
  bool created_ = false;
};

bool render_to_png(Viewer& viewer, OffscreenTarget& target, const std::string& path,
                   std::string& error, HeadlessLabels* labels = nullptr,
                   ContactSheet* sheet = nullptr) {
  const ViewerOptions& options = *viewer.options;
  target.bind();
  viewer.scene.render(options.width, options.height, viewer.camera);
  if (labels) labels->draw(viewer, options.width, options.height);
  std::vector<unsigned char> pixels;
  target.read_rgba(pixels);
  if (sheet) sheet->add(pixels);
  const GLenum gl_error = glGetError();
  if (gl_error != GL_NO_ERROR) {
    error = "GL error " + std::to_string(gl_error) + " rendering";
    return false;
  }
  return write_png(path, options.width, options.height, pixels, error);
}

// The --frames of the take, then of each --also-take in turn (numbered on, one contact sheet):
// without --fps, each take's share of the frames spread over it; with --fps, the takes one after
// another at that rate (a take of duration d gives floor(d fps) + 1 frames).
bool render_take_frames(Viewer& viewer, OffscreenTarget& target, HeadlessLabels* labels,
                        ContactSheet& sheet, std::string& error) {
  const ViewerOptions& options = *viewer.options;
  RuntimeHost& host = *viewer.host;
  const size_t takes = options.also_takes.size() + 1;
  size_t take = 0, first_of_take = 0;
  double offset = 0.0;  // --fps: the frame time the current take starts at
  for (int index = 0; index < options.frame_count; ++index) {
    const size_t share = size_t(options.frame_count) / takes +
                         (take < size_t(options.frame_count) % takes ? 1u : 0u);
    double time = 0.0;
    bool next = false;
    if (options.fps > 0.0f) {
      time = index / static_cast<double>(options.fps) - offset;
      next = time > host.source().duration() + 1e-9 && take + 1 < takes;
    } else {
      next = size_t(index) - first_of_take >= share;
    }
    if (next) {
      std::string warning;
      if (!host.open_take(options, options.also_takes[take], warning, error)) return false;
      if (!warning.empty()) std::fprintf(stderr, "romface_viewer: warning: %s\n", warning.c_str());
      ++take;
      first_of_take = size_t(index);
      offset = index / static_cast<double>(options.fps > 0.0f ? options.fps : 1.0f);
      time = 0.0;
    }
    const double duration = host.source().duration();
    if (options.fps <= 0.0f) {
      const size_t n = size_t(options.frame_count) / takes +
                       (take < size_t(options.frame_count) % takes ? 1u : 0u);
      time = n > 1 ? duration * double(size_t(index) - first_of_take) / double(n - 1) : 0.0;
    }
    host.show_time(std::min(time, duration));
    if (!viewer.update_scene(static_cast<float>(time), error)) return false;
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", index);
    const std::string path = (std::filesystem::path(options.out_dir) / name).string();
    if (!render_to_png(viewer, target, path, error, labels, &sheet)) return false;
    std::printf("%s\n", path.c_str());
  }
  return true;
}

unsigned long long stream_frame(const RuntimeHost& host) {
  LiveStatus status;
  host.live_status(status);
  return static_cast<unsigned long long>(status.last_frame_number);
}

// Headless live renders end with this when no frame arrives for --live-timeout seconds.
int live_timeout(const Viewer& viewer, int images_written) {
  LiveStatus status;
  viewer.host->live_status(status);
  char seconds[32];
  std::snprintf(seconds, sizeof seconds, "%g s",
                static_cast<double>(viewer.options->live_timeout_seconds));
  if (!status.has_frame)
    return fail("no live frame arrived within " + std::string(seconds) + " on " + status.transport +
                (status.message.empty() ? std::string() : ": " + status.message));
  return fail("the live stream on " + status.transport + " stopped: no new frame for " + seconds +
              " after stream frame " + std::to_string(status.last_frame_number) + " (" +
              std::to_string(images_written) + " of " +
              std::to_string(viewer.options->frame_count) + " images written)");
}

// Milliseconds from the arrival of the frame last solved to now.
double milliseconds_since_frame(const RuntimeHost& host) {
  LiveStatus status;
  host.live_status(status);
  return status.seconds_since_frame * 1e3;
}

// Live --screenshot: waits for the first frame, solves the stream as it arrives for
// kLiveScreenshotSettleSeconds, renders the last frame solved. Live --frames: one image per newly
// arrived frame, each solved from a poll right before it (frames that arrive while an image
// renders are skipped: the newest is the one shown, as in the window).
int run_headless_live(Viewer& viewer, OffscreenTarget& target, HeadlessLabels* labels) {
  using Clock = std::chrono::steady_clock;
  const ViewerOptions& options = *viewer.options;
  RuntimeHost& host = *viewer.host;
  const double timeout = options.live_timeout_seconds;
  std::string error;
  if (!viewer.update_scene(0.0f, error)) return fail(error);
  viewer.frame_camera(options.width, options.height);
  std::fflush(stdout);  // the address (port 0: the port) before the wait
  if (options.frame_count == 0) {
    if (!host.wait_for_live_frame(timeout)) return live_timeout(viewer, 0);
    host.update(0.0);
    const Clock::time_point settled =
        Clock::now() + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(kLiveScreenshotSettleSeconds));
    for (;;) {
      const double remaining = std::chrono::duration<double>(settled - Clock::now()).count();
      if (remaining <= 0.0) break;
      if (host.wait_for_live_frame(remaining)) host.update(0.0);
    }
    const double latency = milliseconds_since_frame(host);
    if (!viewer.update_scene(0.0f, error)) return fail(error);
    if (!render_to_png(viewer, target, options.screenshot_path, error, labels)) return fail(error);
    std::printf(
        "romface_viewer: wrote %s (%dx%d, %d MSAA samples, stream frame %llu, solved %.2f ms "
        "after it arrived)\n",
        options.screenshot_path.c_str(), options.width, options.height, target.samples(),
        stream_frame(host), latency);
    viewer.print_solve_times();
    return 0;
  }
  double latency_sum = 0.0, latency_max = 0.0;
  for (int index = 0; index < options.frame_count; ++index) {
    if (!host.wait_for_live_frame(timeout)) return live_timeout(viewer, index);
    host.update(0.0);  // polls right before the solve: the newest frame
    const double latency = milliseconds_since_frame(host);
    latency_sum += latency;
    latency_max = std::max(latency_max, latency);
    if (!viewer.update_scene(0.0f, error)) return fail(error);
    char name[32];
    std::snprintf(name, sizeof name, "frame_%04d.png", index);
    const std::string path = (std::filesystem::path(options.out_dir) / name).string();
    if (!render_to_png(viewer, target, path, error, labels)) return fail(error);
    std::printf("%s stream frame %llu (solved %.2f ms after it arrived)\n", path.c_str(),
                stream_frame(host), latency);
    std::fflush(stdout);
  }
  LiveStatus status;
  host.live_status(status);
  std::printf(
      "romface_viewer: wrote %d frames (%dx%d) to %s; %llu stream frames arrived, %llu "
      "lost in transit; solved on average %.2f ms (at most %.2f ms) after arrival\n",
      options.frame_count, options.width, options.height, options.out_dir.c_str(),
      static_cast<unsigned long long>(status.frames),
      static_cast<unsigned long long>(status.dropped), latency_sum / options.frame_count,
      latency_max);
  viewer.print_solve_times();
  return 0;
}

// --screenshot: solves every take frame up to --time (as playback does), renders, writes.
// --frames: N frames spread over the take (or --fps apart), solved in order.
int run_headless(Viewer& viewer) {
  const ViewerOptions& options = *viewer.options;
  OffscreenTarget target;
  std::string error;
  if (!target.create(options.width, options.height, options.samples, error)) return fail(error);
  HeadlessLabels labels_storage;
  HeadlessLabels* labels = nullptr;
  if (options.labels && viewer.host) {
    if (!labels_storage.create(options.width, options.height))
      return fail("the labels' renderer (ImGui, OpenGL 3.3) did not start: try --no-labels");
    labels = &labels_storage;
  }
  viewer.print_faces();
  if (options.frame_count > 0) {
    std::error_code filesystem_error;
    std::filesystem::create_directories(options.out_dir, filesystem_error);
    if (filesystem_error)
      return fail(options.out_dir + ": cannot create the folder (" + filesystem_error.message() +
                  ")");
  }
  if (viewer.host && viewer.host->live()) return run_headless_live(viewer, target, labels);
  if (options.frame_count == 0) {
    if (viewer.host) viewer.host->show_time(options.time_seconds);
    if (!viewer.update_scene(options.time_seconds, error)) return fail(error);
    viewer.frame_camera(options.width, options.height);
    if (!render_to_png(viewer, target, options.screenshot_path, error, labels)) return fail(error);
    std::printf("romface_viewer: wrote %s (%dx%d, %d MSAA samples", options.screenshot_path.c_str(),
                options.width, options.height, target.samples());
    if (viewer.host)
      std::printf(", frame %zu at %.3f s", viewer.host->shown_frame(),
                  viewer.host->source().frame_time(viewer.host->shown_frame()));
    std::printf(")\n");
    viewer.print_solve_times();
    return 0;
  }
  viewer.update_scene(0.0f, error);
  viewer.frame_camera(options.width, options.height);
  ContactSheet sheet(options.width, options.height, static_cast<size_t>(options.frame_count));
  if (!render_take_frames(viewer, target, labels, sheet, error)) return fail(error);
  const std::string sheet_path =
      (std::filesystem::path(options.out_dir) / "contact_sheet.png").string();
  if (!write_png(sheet_path, sheet.width(), sheet.height(), sheet.pixels(), error))
    return fail(error);
  std::printf("romface_viewer: wrote %d frames (%dx%d) to %s\n", options.frame_count, options.width,
              options.height, options.out_dir.c_str());
  std::printf("romface_viewer: contact sheet %s (%d x %d tiles of %dx%d)\n", sheet_path.c_str(),
              sheet.columns(), (options.frame_count + sheet.columns() - 1) / sheet.columns(),
              sheet.tile_width(), sheet.tile_height());
  viewer.print_solve_times();
  return 0;
}

struct MouseState {
  OrbitCamera* camera = nullptr;
  bool dragging = false;
  double last_x = 0.0;
  double last_y = 0.0;
  double press_x = 0.0, press_y = 0.0;  // where the left button went down (window points)
  bool clicked = false;                 // released where it was pressed: pick a bone there
};

// Installed before ImGui's backend, which chains to them; they stand back while ImGui has the
// mouse (dragging a slider must not orbit the camera).
void on_mouse_button(GLFWwindow* window, int button, int action, int /*mods*/) {
  auto* state = static_cast<MouseState*>(glfwGetWindowUserPointer(window));
  if (button != GLFW_MOUSE_BUTTON_LEFT) return;
  const bool was_dragging = state->dragging;
  state->dragging = action == GLFW_PRESS && !ImGui::GetIO().WantCaptureMouse;
  glfwGetCursorPos(window, &state->last_x, &state->last_y);
  if (state->dragging) {
    state->press_x = state->last_x;
    state->press_y = state->last_y;
  } else if (was_dragging && action == GLFW_RELEASE &&
             std::hypot(state->last_x - state->press_x, state->last_y - state->press_y) < 4.0) {
    state->clicked = true;
  }
}

void on_cursor(GLFWwindow* window, double x, double y) {
  auto* state = static_cast<MouseState*>(glfwGetWindowUserPointer(window));
  if (!state->dragging) return;
  const float degrees_per_pixel = 0.3f;
  state->camera->orbit(-static_cast<float>(x - state->last_x) * degrees_per_pixel,
                       static_cast<float>(y - state->last_y) * degrees_per_pixel);
  state->last_x = x;
  state->last_y = y;
}

void on_scroll(GLFWwindow* window, double /*x_offset*/, double y_offset) {
  if (ImGui::GetIO().WantCaptureMouse) return;
  static_cast<MouseState*>(glfwGetWindowUserPointer(window))
      ->camera->zoom(static_cast<float>(y_offset));
}

// Window pixels of the point above each face where its method label goes.
void face_label_anchors(const Viewer& viewer, int window_width, int window_height,
                        glm::vec2 anchors[2]) {
  const float aspect = static_cast<float>(window_width) / static_cast<float>(window_height);
  const glm::mat4 view_projection = viewer.camera.projection(aspect) * viewer.camera.view();
  const glm::vec3 low = viewer.scene.head_min(), high = viewer.scene.head_max();
  for (size_t face = 0; face < 2; ++face) {
    const glm::vec3 top = glm::vec3(0.5f * (low.x + high.x), high.y, 0.5f * (low.z + high.z)) +
                          viewer.scene.face_offset(face);
    const glm::vec4 clip = view_projection * glm::vec4(top, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / std::max(clip.w, 1e-6f);
    anchors[face] = glm::vec2((ndc.x * 0.5f + 0.5f) * static_cast<float>(window_width),
                              (0.5f - ndc.y * 0.5f) * static_cast<float>(window_height));
  }
}

// The mapping entry whose bone (as posed on face 0) is drawn nearest window point (x, y), within
// 24 points; SIZE_MAX when none is.
size_t pick_entry(const Viewer& viewer, double x, double y, int window_width, int window_height,
                  float panel_points) {
  const float scene_width = static_cast<float>(window_width) - panel_points;
  if (scene_width <= 0.0f || window_height <= 0) return SIZE_MAX;
  const glm::mat4 view_projection =
      viewer.camera.projection(scene_width / static_cast<float>(window_height)) *
      viewer.camera.view();
  const std::vector<glm::mat4>& joints =
      const_cast<Viewer&>(viewer).scene.poser(0).model_matrices();
  size_t best = SIZE_MAX;
  double best_distance = 24.0;
  for (size_t entry = 0; entry < viewer.tuner.entry_count(); ++entry) {
    const int joint = viewer.model.find_joint(viewer.tuner.entry_bone(entry));
    if (joint < 0 || static_cast<size_t>(joint) >= joints.size()) continue;
    const glm::vec4 clip = view_projection * glm::vec4(glm::vec3(joints[size_t(joint)][3]), 1.0f);
    if (clip.w <= 0.0f) continue;
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    const double px = panel_points + (ndc.x * 0.5f + 0.5f) * scene_width;
    const double py = (0.5f - ndc.y * 0.5f) * static_cast<float>(window_height);
    const double d = std::hypot(px - x, py - y);
    if (d < best_distance) {
      best_distance = d;
      best = entry;
    }
  }
  return best;
}

// The back buffer as a PNG, before it is swapped.
bool write_window(const std::string& path, int width, int height) {
  std::vector<unsigned char> pixels(static_cast<size_t>(width) * static_cast<size_t>(height) * 4);
  glReadBuffer(GL_BACK);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  const size_t row = static_cast<size_t>(width) * 4;
  std::vector<unsigned char> flipped(pixels.size());
  for (int y = 0; y < height; ++y)
    std::copy_n(&pixels[static_cast<size_t>(height - 1 - y) * row], row,
                &flipped[static_cast<size_t>(y) * row]);
  std::string error;
  if (!write_png(path, width, height, flipped, error)) {
    fail(error);
    return false;
  }
  std::printf("romface_viewer: wrote %s (%dx%d, the window)\n", path.c_str(), width, height);
  return true;
}

// The window's callbacks (mouse to the camera, picking) and Dear ImGui on it.
void start_window_ui(GLFWwindow* window, MouseState& mouse) {
  glfwSetWindowUserPointer(window, &mouse);
  glfwSetMouseButtonCallback(window, on_mouse_button);
  glfwSetCursorPosCallback(window, on_cursor);
  glfwSetScrollCallback(window, on_scroll);
  glfwSwapInterval(1);
  glEnable(GL_MULTISAMPLE);
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini beside the user's files
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
}

void stop_window_ui() {
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
}

// The window this frame: the faces go right of the panel; window and framebuffer pixels differ
// on HiDPI screens.
struct WindowLayout {
  int width = 0, height = 0;                // framebuffer pixels
  int window_width = 0, window_height = 0;  // window points
  float panel_points = 0.0f;
  int scene_left = 0;  // framebuffer pixels
};

WindowLayout window_layout(GLFWwindow* window) {
  WindowLayout layout;
  glfwGetFramebufferSize(window, &layout.width, &layout.height);
  glfwGetWindowSize(window, &layout.window_width, &layout.window_height);
  const float pixels_per_point =
      layout.window_width > 0
          ? static_cast<float>(layout.width) / static_cast<float>(layout.window_width)
          : 1.0f;
  layout.panel_points =
      std::min(kPanelWidth + 16.0f, 0.5f * static_cast<float>(layout.window_width));
  layout.scene_left = static_cast<int>(layout.panel_points * pixels_per_point);
  return layout;
}

// A new UI frame, the keys, and (tuning) the files' hot reload: their times looked at twice a
// second.
void begin_ui_frame(Viewer& viewer, double now, double& last_file_check) {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  handle_shortcuts(viewer.host.get(), viewer.ui);
  if (!viewer.tuning) return;
  handle_tuning_shortcuts(viewer.tuner, viewer.ui);
  if (now - last_file_check > 0.5) {
    viewer.tuner.poll_files();
    last_file_check = now;
  }
}

// A click (a press released where it went down) while tuning picks the bone under it.
void pick_clicked_bone(Viewer& viewer, MouseState& mouse, const WindowLayout& layout) {
  if (!mouse.clicked) return;
  mouse.clicked = false;
  if (!viewer.tuning) return;
  const size_t entry = pick_entry(viewer, mouse.last_x, mouse.last_y, layout.window_width,
                                  layout.window_height, layout.panel_points);
  if (entry == SIZE_MAX) return;
  viewer.ui.tune_entry = entry;
  viewer.ui.tune_open = true;
}

// The face labels (compare), then the scene right of the panel and the UI over it.
void draw_window(Viewer& viewer, const WindowLayout& layout) {
  if (viewer.host && viewer.ui.compare && layout.window_width > 0 && layout.window_height > 0) {
    glm::vec2 anchors[2];
    face_label_anchors(viewer, layout.window_width - static_cast<int>(layout.panel_points),
                       layout.window_height, anchors);
    for (glm::vec2& anchor : anchors) anchor.x += layout.panel_points;
    draw_face_labels(*viewer.host, viewer.ui, anchors, 2);
  }
  ImGui::Render();
  if (layout.width > 0 && layout.height > 0) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    viewer.scene.render(layout.width, layout.height, viewer.camera, layout.scene_left);
  }
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

// --ui-screenshot steps a fixed 1/60 s per frame so the picture does not depend on the machine,
// and writes the window at frame 60. A live source counts the frames from the first live frame
// (for --live-timeout at most).
struct UiCapture {
  bool on = false;
  bool live = false;
  double give_up = 0.0;  // glfwGetTime() past which no live frame came
  int frame = 60;        // the frame to write; -1: live, no frame yet

  explicit UiCapture(const Viewer& viewer)
      : on(!viewer.options->ui_screenshot_path.empty()),
        live(on && viewer.host && viewer.host->live()),
        give_up(glfwGetTime() + static_cast<double>(viewer.options->live_timeout_seconds)),
        frame(live ? -1 : 60) {}

  // After drawing `drawn`: true when the run ends here, with its exit code in `result`.
  bool finished(const Viewer& viewer, int drawn, const WindowLayout& layout, int& result) {
    if (live && frame < 0) {
      LiveStatus status;
      viewer.host->live_status(status);
      if (status.has_frame) frame = drawn + 60;
      else if (glfwGetTime() > give_up) {
        result = live_timeout(viewer, 0);
        return true;
      }
    }
    if (!on || drawn != frame) return false;
    result = write_window(viewer.options->ui_screenshot_path, layout.width, layout.height) ? 0 : 1;
    return true;
  }
};

// The window's set-up, then the frame loop: input, playback and solve, the panel, the scene, the
// drawing; then the UI's clean-up.
int run_interactive(GLFWwindow* window, Viewer& viewer) {
  MouseState mouse;
  mouse.camera = &viewer.camera;
  start_window_ui(window, mouse);
  viewer.print_faces();
  if (viewer.host && !viewer.host->live()) {
    viewer.host->timeline().seek(viewer.options->time_seconds);
    viewer.host->timeline().set_playing(true);
  }
  std::string error;
  int result = 0;
  double last_time = glfwGetTime();
  double last_file_check = last_time;
  bool first = true;
  int last_scene_left = -1;
  UiCapture capture(viewer);
  for (int frame = 0; !glfwWindowShouldClose(window) && !viewer.ui.quit; ++frame) {
    glfwPollEvents();
    const double now = glfwGetTime();
    const double elapsed = first ? 0.0 : capture.on ? 1.0 / 60.0 : now - last_time;
    last_time = now;
    begin_ui_frame(viewer, now, last_file_check);
    // Poll (live) or advance (take) and solve first, so the panel describes the frame it is
    // drawn with; the panel's own changes (method, seek) take effect on the next frame.
    if (viewer.host) {
      viewer.host->update(elapsed);
      record_solve_times(*viewer.host, viewer.ui);
    }
    draw_panel(viewer.host.get(), viewer.ui, viewer.tuning ? &viewer.tuner : nullptr);
    const float animation_time =
        viewer.animation >= 0
            ? std::fmod(static_cast<float>(now), std::max(viewer.animation_duration(), 1e-3f))
            : 0.0f;
    if (!viewer.update_scene(animation_time, error)) {
      result = fail(error);
      break;
    }
    const WindowLayout layout = window_layout(window);
    if (first || viewer.ui.reframe || layout.scene_left != last_scene_left) {
      viewer.frame_camera(std::max(layout.width - layout.scene_left, 1),
                          std::max(layout.height, 1));
      viewer.ui.reframe = false;
      first = false;
      last_scene_left = layout.scene_left;
    }
    pick_clicked_bone(viewer, mouse, layout);
    draw_window(viewer, layout);
    if (capture.finished(viewer, frame, layout, result)) break;
    glfwSwapBuffers(window);
  }
  stop_window_ui();
  return result;
}

int run(const ViewerOptions& options) {
  Viewer viewer;
  std::string error;
  if (!viewer.load(options, error)) return fail(error);
  viewer.camera.set_angles(options.yaw_degrees, options.pitch_degrees);

  const bool headless = options.headless();
  glfwSetErrorCallback(print_glfw_error);
  if (!glfwInit()) return fail("cannot initialise GLFW (no display? try xvfb-run -a)");
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, headless ? GLFW_FALSE : GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, headless ? 0 : 4);
  GLFWwindow* window =
      glfwCreateWindow(headless ? 64 : options.width, headless ? 64 : options.height,
                       "romface viewer", nullptr, nullptr);
  if (!window) {
    glfwTerminate();
    return fail("cannot create an OpenGL 3.3 core window");
  }
  glfwMakeContextCurrent(window);

  int result = 1;
  if (epoxy_gl_version() < 33) {
    result =
        fail("OpenGL 3.3 is required, the context has " + std::to_string(epoxy_gl_version() / 10) +
             "." + std::to_string(epoxy_gl_version() % 10));
  } else if (!viewer.scene.create_gl(error)) {
    result = fail(error);
  } else {
    result = headless ? run_headless(viewer) : run_interactive(window, viewer);
  }
  viewer.scene.destroy_gl();  // GL objects go while the context is current
  glfwDestroyWindow(window);
  glfwTerminate();
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  ViewerOptions options;
  std::string error;
  if (!parse_viewer_options(argc, argv, options, error)) {
    std::fprintf(stderr, "romface_viewer: %s\n%s", error.c_str(), viewer_usage());
    return 1;
  }
  if (options.show_help) {
    const uint32_t version = romface_version();
    std::printf("romface_viewer (romface %u.%u.%u)\n%s", (version >> 16) & 0xffu,
                (version >> 8) & 0xffu, version & 0xffu, viewer_usage());
    return 0;
  }
  return run(options);
}
