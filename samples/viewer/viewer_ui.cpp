#include "viewer_ui.h"

#include <cstdio>
#include <string>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>

#include "mapping_tuner.h"
#include "runtime_host.h"

namespace romface_viewer {
namespace {

constexpr romface_method kMethods[] = {ROMFACE_METHOD_DEFAULT,    ROMFACE_METHOD_ROM,
                                       ROMFACE_METHOD_ROM_THESIS, ROMFACE_METHOD_DISPLACEMENT,
                                       ROMFACE_METHOD_DIRECT,     ROMFACE_METHOD_SOLVE};
constexpr int kMethodCount = static_cast<int>(sizeof kMethods / sizeof kMethods[0]);

int method_slot(romface_method method) {
  for (int slot = 0; slot < kMethodCount; ++slot)
    if (kMethods[slot] == method) return slot;
  return 0;
}

bool pressed(int key) { return ImGui::IsKeyPressed(key, true); }

void method_combo(const char* label, RuntimeHost& host, size_t face) {
  const romface_method current = host.driver().face(face).method;
  if (!ImGui::BeginCombo(label, method_label(current))) return;
  for (const romface_method method : kMethods) {
    const bool selected = method == current;
    if (ImGui::Selectable(method_label(method), selected)) host.driver().set_method(face, method);
    if (selected) ImGui::SetItemDefaultFocus();
  }
  ImGui::EndCombo();
}

void timeline_controls(RuntimeHost& host) {
  Timeline& timeline = host.timeline();
  const FrameSource& source = host.source();
  ImGui::Text("frame %zu of 0..%zu at %.2f s", host.shown_frame(), source.frame_count() - 1,
              source.frame_time(host.shown_frame()));
  float time = static_cast<float>(timeline.time());
  ImGui::SetNextItemWidth(-1.0f);
  if (ImGui::SliderFloat("##time", &time, 0.0f, static_cast<float>(timeline.duration()), "%.2f s"))
    timeline.seek(time);
  if (ImGui::Button("|<")) timeline.seek(0.0);
  ImGui::SameLine();
  if (ImGui::Button("<")) timeline.step(-1);
  ImGui::SameLine();
  if (ImGui::Button(timeline.playing() ? "pause" : "play", ImVec2(60.0f, 0.0f)))
    timeline.toggle_playing();
  ImGui::SameLine();
  if (ImGui::Button(">")) timeline.step(1);
  ImGui::SameLine();
  bool loop = timeline.loop();
  if (ImGui::Checkbox("loop", &loop)) timeline.set_loop(loop);
  float speed = timeline.speed();
  if (ImGui::SliderFloat("speed", &speed, Timeline::kMinSpeed, Timeline::kMaxSpeed, "%.2fx",
                         ImGuiSliderFlags_Logarithmic))
    timeline.set_speed(speed);
}

void face_status(const RuntimeHost& host, const UiState& state, size_t face_index) {
  const Face& face = host.driver().face(face_index);
  ImGui::Text("%s: solve %.0f ns (avg %.0f ns)", method_label(face.method), face.solve_nanoseconds,
              state.solve_nanoseconds_average[face_index]);
  ImGui::Text("markers missing %u (outliers %u), held %u", face.info.missing_markers,
              face.info.outlier_markers, face.info.held_markers);
  ImGui::Text("bones clamped %u, in contact %u", face.info.clamped_bones,
              face.info.constrained_bones);
  if (face.info.fit_iterations > 0)  // method solve: the skin points' distance from the targets
    ImGui::Text("skin fit rms %.3f mm (%u evaluations)",
                1000.0 * static_cast<double>(face.info.fit_rms), face.info.fit_iterations);
  if (face.info.stabilised) {
    const romface_profile* profile = host.driver().profile();
    const char* units = profile != nullptr ? romface_profile_units(profile) : nullptr;
    ImGui::Text("head fit rms %.3f %s", static_cast<double>(face.info.stabilise_rms),
                units != nullptr ? units : "(capture units)");
  } else ImGui::Text("head fit: none this frame");
  const romface_rig* rig = host.driver().rig();
  std::string clamped;
  for (size_t bone = 0; bone < face.clamped.size(); ++bone)
    if (face.clamped[bone] > 0.0f)
      clamped += std::string(clamped.empty() ? "" : ", ") + romface_rig_bone_name(rig, bone);
  ImGui::TextWrapped("at a limit: %s", clamped.empty() ? "none" : clamped.c_str());
}

// The "Live" section: who sends, how fast, what is lost or hidden, and what to check.
void live_section(const RuntimeHost& host) {
  LiveStatus status;
  if (!host.live_status(status)) return;
  ImGui::Separator();
  ImGui::TextUnformatted("Live");
  ImGui::SameLine();
  const ImVec4 good(0.45f, 0.85f, 0.45f, 1.0f), warn(1.0f, 0.75f, 0.3f, 1.0f),
      bad(1.0f, 0.4f, 0.4f, 1.0f);
  const bool flowing = status.has_frame && !status.stale;
  ImGui::TextColored(flowing        ? good
                     : status.stale ? bad
                                    : warn,
                     "%s",
                     flowing            ? "receiving"
                     : status.stale     ? "stalled"
                     : status.connected ? "connected, no frames"
                                        : "waiting");
  ImGui::SameLine();
  ImGui::TextUnformatted(status.transport.c_str());
  if (!status.server.empty()) ImGui::TextWrapped("server %s", status.server.c_str());
  if (!status.marker_set.empty()) ImGui::Text("marker set %s", status.marker_set.c_str());
  if (!status.message.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, status.stale || !status.connected ? bad : warn);
    ImGui::TextWrapped("%s", status.message.c_str());
    ImGui::PopStyleColor();
  }
  if (status.rate_hz > 0.0) ImGui::Text("rate %.1f Hz", status.rate_hz);
  else ImGui::TextUnformatted("rate unknown");
  ImGui::SameLine();
  ImGui::Text("  markers %zu of %zu", status.markers_matched, status.markers_expected);
  if (status.has_frame)
    ImGui::Text("frame %llu, %.0f ms ago",
                static_cast<unsigned long long>(status.last_frame_number),
                status.seconds_since_frame * 1e3);
  else ImGui::TextUnformatted("frame: none yet");
  ImGui::Text("frames %llu, dropped %llu", static_cast<unsigned long long>(status.frames),
              static_cast<unsigned long long>(status.dropped));
  ImGui::Text("occluded %llu now, %llu in all", static_cast<unsigned long long>(status.occluded),
              static_cast<unsigned long long>(status.occluded_total));
  if (!status.details.empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyle().Colors[ImGuiCol_TextDisabled]);
    ImGui::TextWrapped("%s", status.details.c_str());
    ImGui::PopStyleColor();
  }
}

}  // namespace

void handle_shortcuts(RuntimeHost* host, UiState& state) {
  if (ImGui::GetIO().WantCaptureKeyboard) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) state.quit = true;
  if (!host) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_O, false)) {
    state.overlay = !state.overlay;
    state.reframe = true;
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_C, false)) {
    state.compare = !state.compare;
    state.reframe = true;
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_M, false)) {
    // The next method the runtime takes (solve needs the mapping's attachments).
    int next = method_slot(host->driver().face(0).method);
    for (int tries = 0; tries < kMethodCount; ++tries) {
      next = (next + 1) % kMethodCount;
      if (host->driver().set_method(0, kMethods[next])) break;
    }
  }
  if (host->live()) return;
  Timeline& timeline = host->timeline();
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)) timeline.toggle_playing();
  if (pressed(GLFW_KEY_LEFT)) timeline.step(-1);
  if (pressed(GLFW_KEY_RIGHT)) timeline.step(1);
  if (ImGui::IsKeyPressed(GLFW_KEY_HOME, false)) timeline.seek(0.0);
  if (ImGui::IsKeyPressed(GLFW_KEY_L, false)) timeline.set_loop(!timeline.loop());
  if (ImGui::IsKeyPressed(GLFW_KEY_EQUAL, false) || ImGui::IsKeyPressed(GLFW_KEY_KP_ADD, false))
    timeline.faster();
  if (ImGui::IsKeyPressed(GLFW_KEY_MINUS, false) ||
      ImGui::IsKeyPressed(GLFW_KEY_KP_SUBTRACT, false))
    timeline.slower();
}

namespace {

// One value of the mapping as a drag box; edits merge while the same box is dragged.
bool drag_value(const char* label, float& value, float speed, const char* format, UiState& state,
                bool& merge) {
  const unsigned id = ImGui::GetID(label);
  const bool changed = ImGui::DragFloat(label, &value, speed, 0.0f, 0.0f, format);
  if (ImGui::IsItemActivated()) state.drag_id = 0;
  merge = changed && state.drag_id == id;
  if (changed) state.drag_id = id;
  return changed;
}

const char* const kBoneMethods[] = {"", "rom", "rom_thesis", "displacement", "direct", "solve"};

// The tuner's error (the last good mapping keeps solving), an edit conflict and its status.
void tuning_messages(const MappingTuner& tuner) {
  if (!tuner.error().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
    ImGui::TextWrapped("%s (the last good mapping keeps solving)", tuner.error().c_str());
    ImGui::PopStyleColor();
  }
  if (!tuner.conflict().empty()) {
    ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.75f, 0.3f, 1.0f));
    ImGui::TextWrapped("%s", tuner.conflict().c_str());
    ImGui::PopStyleColor();
  }
  if (!tuner.status().empty()) ImGui::TextDisabled("%s", tuner.status().c_str());
}

// The bone to tune, picked from the mapping's entries (or by a click on the face).
void bone_picker(const MappingTuner& tuner, UiState& state) {
  const size_t entries = tuner.entry_count();
  std::string current =
      state.tune_entry < entries ? tuner.entry_bone(state.tune_entry) : "(a bone)";
  ImGui::SetNextItemWidth(-1.0f);
  if (ImGui::BeginCombo("##bone", current.c_str())) {
    for (size_t entry = 0; entry < entries; ++entry) {
      const std::string label = tuner.entry_bone(entry) + "##" + std::to_string(entry);
      if (ImGui::Selectable(label.c_str(), entry == state.tune_entry)) state.tune_entry = entry;
    }
    ImGui::EndCombo();
  }
  ImGui::TextDisabled("or click a bone on the face");
}

// Its marker and its method (empty: the mapping's).
void bone_driver(MappingTuner& tuner, size_t entry, const std::string& base) {
  ImGui::Text("driven by %s",
              tuner.string(base + "/marker")
                  .value_or(tuner.string(base + "/markers/0").value_or("several markers"))
                  .c_str());
  const std::string method = tuner.string(base + "/method").value_or("");
  if (ImGui::BeginCombo("method##bone", method.empty() ? "(the mapping's)" : method.c_str())) {
    for (const char* name : kBoneMethods)
      if (ImGui::Selectable(*name ? name : "(the mapping's)", method == name))
        tuner.set_method(entry, name);
    ImGui::EndCombo();
  }
}

// Translation limits, per axis a min and a max box in mm (the mapping's are metres).
void limit_boxes(MappingTuner& tuner, size_t entry, const std::string& base, UiState& state) {
  if (tuner.entry_rotational(entry) && !tuner.number(base + "/limits/min/0")) return;
  ImGui::TextUnformatted("limits, mm from rest (min, max)");
  static const char* const kAxis[3] = {"x", "y", "z"};
  bool merge = false;
  for (int axis = 0; axis < 3; ++axis) {
    for (bool max : {false, true}) {
      const std::string pointer =
          base + (max ? "/limits/max/" : "/limits/min/") + std::to_string(axis);
      const std::optional<double> metres = tuner.number(pointer);
      if (!metres) continue;
      float mm = static_cast<float>(*metres * 1000.0);
      if (max) ImGui::SameLine();
      ImGui::SetNextItemWidth(110.0f);
      const std::string label = std::string(max ? "max " : "min ") + kAxis[axis];
      if (drag_value(label.c_str(), mm, 0.02f, "%.2f", state, merge))
        tuner.set_limit(entry, max, axis, static_cast<double>(mm) / 1000.0, merge);
    }
  }
}

// Per rotation channel: its axis and driver, and a min and a max box in degrees.
void angle_boxes(MappingTuner& tuner, size_t entry, const std::string& base, UiState& state) {
  bool merge = false;
  for (size_t channel = 0; channel < tuner.entry_channel_count(entry); ++channel) {
    const std::string pointer = base + "/rotation/" + std::to_string(channel);
    ImGui::Text("turn about %s, driven by %s (degrees)",
                tuner.string(pointer + "/axis").value_or("an axis").c_str(),
                tuner.string(pointer + "/driver").value_or("?").c_str());
    for (bool max : {false, true}) {
      const std::optional<double> degrees = tuner.number(pointer + (max ? "/max_deg" : "/min_deg"));
      if (!degrees) continue;
      float value = static_cast<float>(*degrees);
      if (max) ImGui::SameLine();
      ImGui::SetNextItemWidth(110.0f);
      const std::string label = (max ? "max##" : "min##") + std::to_string(channel);
      if (drag_value(label.c_str(), value, 0.1f, "%.1f", state, merge))
        tuner.set_angle(entry, channel, max, static_cast<double>(value), merge);
    }
  }
}

// The bone's gain and saturation (hard, or soft with its knee).
void gain_and_saturation(MappingTuner& tuner, size_t entry, const std::string& base,
                         UiState& state) {
  bool merge = false;
  float gain = static_cast<float>(tuner.number(base + "/gain").value_or(1.0));
  ImGui::SetNextItemWidth(110.0f);
  if (drag_value("gain", gain, 0.01f, "%.2f", state, merge) && gain >= 0.0f)
    tuner.set_gain(entry, static_cast<double>(gain), merge);
  const bool soft = tuner.string(base + "/saturation").value_or("") == "soft" ||
                    tuner.string(base + "/saturation/type").value_or("") == "soft";
  float knee = static_cast<float>(tuner.number(base + "/saturation/knee").value_or(0.8));
  ImGui::SameLine();
  bool soft_box = soft;
  if (ImGui::Checkbox("soft limit", &soft_box))
    tuner.set_saturation(entry, soft_box ? "soft" : "hard", static_cast<double>(knee));
  if (soft) {
    ImGui::SetNextItemWidth(-1.0f);
    if (ImGui::SliderFloat("##knee", &knee, 0.05f, 0.95f, "knee %.2f"))
      tuner.set_saturation(entry, "soft", static_cast<double>(knee));
  }
}

// Smoothing is the solver's (every bone; the engine sets it in romface_solver_desc).
void smoothing_controls(RuntimeHost& host, UiState& state) {
  romface_smoothing_desc smoothing = host.driver().smoothing();
  bool enabled = smoothing.enabled != 0;
  bool smoothing_changed = ImGui::Checkbox("smoothing (solver, all bones)", &enabled);
  if (enabled) {
    ImGui::SetNextItemWidth(110.0f);
    smoothing_changed |=
        ImGui::DragFloat("min cutoff Hz", &smoothing.min_cutoff, 0.02f, 0.05f, 30.0f, "%.2f");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110.0f);
    smoothing_changed |= ImGui::DragFloat("beta", &smoothing.beta, 0.01f, 0.0f, 10.0f, "%.2f");
  }
  if (smoothing_changed) {
    smoothing.enabled = enabled ? 1 : 0;
    std::string error;
    if (!host.set_smoothing(smoothing, error)) state.save_message = error;
  }
}

// History (the bone's and the mapping's) and saving.
void history_and_saving(MappingTuner& tuner, size_t entry, UiState& state) {
  ImGui::BeginDisabled(!tuner.document().can_undo_bone(entry));
  if (ImGui::Button("undo bone")) tuner.undo_entry(entry);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!tuner.document().can_redo_bone(entry));
  if (ImGui::Button("redo bone")) tuner.redo_entry(entry);
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!tuner.document().can_undo());
  if (ImGui::Button("undo")) tuner.undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!tuner.document().can_redo());
  if (ImGui::Button("redo")) tuner.redo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!tuner.modified());
  if (ImGui::Button("save")) {
    std::string error;
    state.save_message = tuner.save(error) ? tuner.status() : error;
  }
  ImGui::SameLine();
  if (ImGui::Button("revert")) tuner.revert();
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("load %s as it is on disk (unsaved edits are dropped)",
                      tuner.mapping_path().c_str());
  ImGui::EndDisabled();
  if (tuner.modified()) ImGui::TextDisabled("unsaved changes to %s", tuner.mapping_path().c_str());
}

void tuning_section(MappingTuner& tuner, UiState& state) {
  ImGuiTreeNodeFlags flags = state.tune_open ? ImGuiTreeNodeFlags_DefaultOpen : 0;
  if (!ImGui::CollapsingHeader("tune the mapping", flags)) return;
  state.tune_open = true;
  tuning_messages(tuner);
  bone_picker(tuner, state);
  if (state.tune_entry >= tuner.entry_count()) return;
  const size_t entry = state.tune_entry;
  const std::string base = "/bones/" + std::to_string(entry);
  bone_driver(tuner, entry, base);
  limit_boxes(tuner, entry, base, state);
  angle_boxes(tuner, entry, base, state);
  gain_and_saturation(tuner, entry, base, state);
  smoothing_controls(tuner.host(), state);
  history_and_saving(tuner, entry, state);
}

}  // namespace

void handle_tuning_shortcuts(MappingTuner& tuner, UiState& state) {
  ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || !io.KeyCtrl) return;
  if (ImGui::IsKeyPressed(GLFW_KEY_Z, false)) {
    if (io.KeyShift) tuner.redo();
    else tuner.undo();
  }
  if (ImGui::IsKeyPressed(GLFW_KEY_Y, false)) tuner.redo();
  if (ImGui::IsKeyPressed(GLFW_KEY_S, false) && tuner.modified()) {
    std::string error;
    state.save_message = tuner.save(error) ? tuner.status() : error;
  }
}

void draw_panel(RuntimeHost* host, UiState& state, MappingTuner* tuner) {
  ImGui::SetNextWindowPos(ImVec2(8.0f, 8.0f), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSizeConstraints(ImVec2(kPanelWidth, 0.0f), ImVec2(kPanelWidth, 1e6f));
  ImGui::Begin("romface", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
  if (!host) {
    ImGui::TextWrapped("No take: pass --profile, --mapping and --take to drive the face.");
    ImGui::End();
    return;
  }
  ImGui::TextWrapped("%s", host->source().description().c_str());
  if (host->live()) {
    live_section(*host);
  } else {
    timeline_controls(*host);
  }
  ImGui::Separator();
  method_combo("method", *host, 0);
  if (ImGui::Checkbox("compare", &state.compare)) state.reframe = true;
  if (state.compare) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1.0f);
    method_combo("##compare method", *host, 1);
  }
  // Method solve's pull toward rom (docs/method.md 4.9), live on every face: only with attachments.
  float prior = host->driver().solve_prior();
  if (prior > 0.0f &&
      ImGui::SliderFloat("solve prior", &prior, 1e-5f, 1.0f, "%.5f", ImGuiSliderFlags_Logarithmic))
    host->driver().set_solve_prior(prior);
  if (ImGui::Checkbox("marker overlay", &state.overlay)) state.reframe = true;
  if (state.overlay) {
    ImGui::SameLine();
    if (ImGui::Checkbox("beside the head", &state.overlay_beside)) state.reframe = true;
  }
  ImGui::Separator();
  face_status(*host, state, 0);
  if (state.compare) {
    ImGui::Separator();
    face_status(*host, state, 1);
  }
  if (tuner) {
    ImGui::Separator();
    tuning_section(*tuner, state);
  }
  ImGui::Separator();
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyle().Colors[ImGuiCol_TextDisabled]);
  ImGui::TextWrapped(
      "Space play/pause, Left/Right frame step, Home rest, M method, C compare, O markers, "
      "L loop, +/- speed, Esc quit. Drag to orbit, wheel to zoom.");
  ImGui::PopStyleColor();
  ImGui::End();
}

void draw_face_labels(const RuntimeHost& host, const UiState& state, const glm::vec2* anchors,
                      size_t count) {
  ImDrawList* draw_list = ImGui::GetForegroundDrawList();
  for (size_t face = 0; face < count && face < (state.compare ? 2u : 1u); ++face) {
    const char* text = method_label(host.driver().face(face).method);
    const ImVec2 size = ImGui::CalcTextSize(text);
    const ImVec2 position(anchors[face].x - 0.5f * size.x, anchors[face].y - size.y);
    draw_list->AddText(ImVec2(position.x + 1.0f, position.y + 1.0f), IM_COL32(0, 0, 0, 200), text);
    draw_list->AddText(position, IM_COL32(255, 255, 255, 255), text);
  }
}

void record_solve_times(const RuntimeHost& host, UiState& state) {
  if (host.frames_solved() == 0) return;
  for (size_t face = 0; face < 2; ++face) {
    double& average = state.solve_nanoseconds_average[face];
    const double latest = host.driver().face(face).solve_nanoseconds;
    average = average == 0.0 ? latest : 0.95 * average + 0.05 * latest;
  }
}

}  // namespace romface_viewer
