#include "playback.h"

#include <algorithm>
#include <cmath>

namespace romface_viewer {

void Timeline::advance(double wall_seconds) {
  if (!playing_) return;
  const double end = duration();
  time_ += wall_seconds * static_cast<double>(speed_);
  if (time_ <= end) return;
  if (loop_ && end > 0.0) {
    time_ = std::fmod(time_, end);
  } else {
    time_ = end;
    playing_ = false;
  }
}

void Timeline::toggle_playing() {
  if (!playing_ && !loop_ && time_ >= duration()) time_ = 0.0;
  playing_ = !playing_;
}

void Timeline::set_speed(float speed) { speed_ = std::clamp(speed, kMinSpeed, kMaxSpeed); }

void Timeline::seek(double time) { time_ = std::clamp(time, 0.0, duration()); }

void Timeline::step(int frames) {
  playing_ = false;
  const long last = static_cast<long>(source_->frame_count()) - 1;
  if (last < 0) return;
  const long target = std::clamp(static_cast<long>(frame()) + frames, 0L, last);
  time_ = source_->frame_time(static_cast<size_t>(target));
}

TakePlayback::TakePlayback(const FrameSource& source, FaceDriver& driver)
    : source_(&source), driver_(&driver) {
  markers_.resize(source.marker_count() * 3);
  prepared_.resize(source.marker_count() * 3);
}

void TakePlayback::show(size_t frame) {
  frame = std::min(frame, source_->frame_count() - 1);
  frames_solved_ = 0;
  if (solved_any_ && frame == shown_) return;
  size_t next = solved_any_ ? shown_ + 1 : 0;
  if (solved_any_ && frame < shown_) {
    driver_->reset();
    next = 0;
  }
  for (size_t index = next; index <= frame; ++index) {
    source_->read_frame(index, markers_.data());
    driver_->solve(markers_.data(), source_->frame_time(index), source_->frame_flags());
    ++frames_solved_;
  }
  shown_ = frame;
  solved_any_ = true;
  driver_->prepare(markers_.data(), source_->frame_flags(), prepared_.data());
}

}  // namespace romface_viewer
