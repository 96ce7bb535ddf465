// Take playback, GL-free. Timeline: the play head (play/pause, speed, loop, frame step, scrub).
// TakePlayback: turns the play head into solved frames, as an engine's per-frame update would.
#pragma once

#include <cstddef>
#include <vector>

#include "face_driver.h"
#include "frame_source.h"

namespace romface_viewer {

class Timeline {
 public:
  static constexpr float kMinSpeed = 1.0f / 16.0f;
  static constexpr float kMaxSpeed = 8.0f;

  explicit Timeline(const FrameSource& source) : source_(&source) {}

  double time() const { return time_; }
  double duration() const { return source_->duration(); }
  size_t frame() const { return source_->frame_at(time_); }
  bool playing() const { return playing_; }
  float speed() const { return speed_; }
  bool loop() const { return loop_; }

  // Moves the play head by `wall_seconds * speed` when playing. At the end it wraps (loop) or
  // stops there.
  void advance(double wall_seconds);
  // Play from the start again when paused at the end without looping.
  void toggle_playing();
  void set_playing(bool playing) { playing_ = playing; }
  void set_speed(float speed);
  void faster() { set_speed(speed_ * 2.0f); }
  void slower() { set_speed(speed_ * 0.5f); }
  void set_loop(bool loop) { loop_ = loop; }
  void seek(double time);  // clamped to [0, duration]
  // Pauses and moves to the frame `frames` after (or before) the current one.
  void step(int frames);

 private:
  const FrameSource* source_;
  double time_ = 0.0;
  bool playing_ = false;
  float speed_ = 1.0f;
  bool loop_ = false;
};

class TakePlayback {
 public:
  TakePlayback(const FrameSource& source, FaceDriver& driver);

  // Shows frame `frame`: solves every frame after the last solved one up to it, so the solvers'
  // hold/ease state is what uninterrupted playback gives. Going back (scrub, loop) resets the
  // solvers and replays from the first frame.
  void show(size_t frame);
  size_t shown_frame() const { return shown_; }
  // The next show() replays from the first frame (the rig was rebuilt: new solvers).
  void invalidate() { solved_any_ = false; }
  // The shown frame's markers, rig order, as the source delivers them and as the solver
  // prepared them (stabilised, jaw removed).
  const std::vector<float>& markers() const { return markers_; }
  const std::vector<float>& prepared_markers() const { return prepared_; }
  // Solves done by the last show() (1 in steady playback).
  size_t frames_solved() const { return frames_solved_; }

 private:
  const FrameSource* source_;
  FaceDriver* driver_;
  std::vector<float> markers_;
  std::vector<float> prepared_;
  size_t shown_ = 0;
  bool solved_any_ = false;
  size_t frames_solved_ = 0;
};

}  // namespace romface_viewer
