// Where marker frames come from. A FrameSource delivers frames in the rig's marker order
// (romface_rig_marker_name), capture units of the profile, NaN for a missing marker.
//   TakeSource (take_source.h): a take on disk (TRC, C3D or baked .take), seekable, with a timeline.
//   LiveSource (to come, on editor_tools/core/stream_receiver.h): frames as they arrive over UDP;
//   frame_count() is 0 and the host calls poll() once per display frame instead of seeking.
#ifndef ROMFACE_VIEWER_FRAME_SOURCE_H
#define ROMFACE_VIEWER_FRAME_SOURCE_H

#include <cstddef>
#include <cstdint>
#include <string>

namespace romface_viewer {

class FrameSource {
 public:
  virtual ~FrameSource() = default;

  // For the UI and messages, e.g. "AnimFace_JawMoCap.trc (TRC, raw, 1590 frames at 60 Hz)".
  virtual std::string description() const = 0;
  // ROMFACE_FRAME_RAW (the solver stabilises) or ROMFACE_FRAME_CLEANED (baked, cleaned takes).
  virtual uint32_t frame_flags() const = 0;
  // Number of rig markers per frame.
  virtual size_t marker_count() const = 0;

  // Seekable sources. A live source has no frames to seek (frame_count() == 0).
  virtual size_t frame_count() const = 0;
  virtual double rate_hz() const = 0;
  // Seconds from the first frame (the first frame is at 0), non-decreasing.
  virtual double frame_time(size_t frame) const = 0;
  // Writes marker_count() * 3 floats of frame `frame` (< frame_count()).
  virtual void read_frame(size_t frame, float* markers) const = 0;

  // Live sources: the newest frame that arrived since the last call, with its time in seconds;
  // false when none did.
  virtual bool poll(float* /*markers*/, double& /*time*/) { return false; }
  // Counters for the UI (frames received, dropped ...); empty for takes.
  virtual std::string status() const { return std::string(); }

  double duration() const { return frame_count() > 1 ? frame_time(frame_count() - 1) : 0.0; }
  // The last frame whose time is <= `time` (the first frame for earlier times).
  size_t frame_at(double time) const;
};

}  // namespace romface_viewer

#endif
