// The interactive viewer's Dear ImGui panel and keyboard shortcuts. Never used headless, so
// offscreen images do not depend on the UI.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include <cstddef>

#include <glm/glm.hpp>

namespace romface_viewer {

class RuntimeHost;
class MappingTuner;

constexpr float kPanelWidth = 380.0f;  // points; the faces are drawn right of the panel

// What the panel and the keys switch besides the host's timeline and methods.
struct UiState {
  bool compare = false;
  bool overlay = false;
  bool overlay_beside = false;  // the overlay left of the head, not on the face
  bool quit = false;
  bool reframe = false;  // the scene's extent changed: frame the camera again
  double solve_nanoseconds_average[2] = {0.0, 0.0};  // smoothed, per face
  // Tuning: the mapping entry being tuned (SIZE_MAX: none), the section open, the slider being
  // dragged (its edits merge into one undo step), what the last save said.
  size_t tune_entry = SIZE_MAX;
  bool tune_open = false;
  unsigned drag_id = 0;
  std::string save_message;
};

// Keys (when ImGui does not want the keyboard): Space play/pause, Left/Right frame step, Home
// rest (first frame), M cycle method, C compare, O overlay, L loop, +/- speed, Esc quit.
void handle_shortcuts(RuntimeHost* host, UiState& state);

// The control panel. `host` may be null (a model without a take); `tuner` null: no tuning.
void draw_panel(RuntimeHost* host, UiState& state, MappingTuner* tuner = nullptr);
// Ctrl+Z / Ctrl+Shift+Z (or Ctrl+Y) undo and redo the mapping, Ctrl+S saves it.
void handle_tuning_shortcuts(MappingTuner& tuner, UiState& state);

// Method names above the faces. `anchors` are the faces' label points in window pixels.
void draw_face_labels(const RuntimeHost& host, const UiState& state, const glm::vec2* anchors,
                      size_t count);

// Folds the last solve times into the panel's averages.
void record_solve_times(const RuntimeHost& host, UiState& state);

}  // namespace romface_viewer
