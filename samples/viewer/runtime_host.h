// Everything the viewer needs to host the runtime for one model: the skeleton description from
// the glTF skin, the FaceDriver (profile, mapping, rig, solvers) and the frame source with its
// timeline (a take) or its live stream.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "face_driver.h"
#include "frame_source.h"
#include "playback.h"
#include "runtime_skeleton.h"
#include "viewer_options.h"

namespace romface_gltf {
struct GltfModel;
}

namespace romface_viewer {

class RuntimeHost {
 public:
  explicit RuntimeHost(const romface_gltf::GltfModel& model) : skeleton_(model) {}

  // Loads what `options` names. `warning` receives notes (markers the take lacks).
  bool open(const ViewerOptions& options, std::string& warning, std::string& error);
  // Plays another take (TRC, C3D or .take) with the same rig, from its start, the solvers' history
  // forgotten; the old one stays on error. (The headless --also-take sequence.)
  bool open_take(const ViewerOptions& options, const std::string& path, std::string& warning,
                 std::string& error);
  // The take being played ("" when live).
  const std::string& take_path() const { return take_path_; }

  // The mapping (JSON text) or the profile (a file) replaced while playing: the rig and the
  // solvers are rebuilt and a take replays up to the frame it shows (the play head stays). On
  // failure the last good mapping keeps solving and `error` says why (file, JSON path).
  bool reload_mapping(const std::string& mapping_text, const std::string& source,
                      std::string& error);
  bool reload_profile(const std::string& profile_path, std::string& error);
  // New solvers with this smoothing; a take replays to the frame it shows.
  bool set_smoothing(const romface_smoothing_desc& smoothing, std::string& error);

  FaceDriver& driver() { return driver_; }
  const FaceDriver& driver() const { return driver_; }
  const FrameSource& source() const { return *source_; }
  bool live() const { return source_->frame_count() == 0; }
  // Takes only.
  Timeline& timeline() { return *timeline_; }
  const Timeline& timeline() const { return *timeline_; }

  // Takes: moves the play head by `wall_seconds` and solves up to the frame it shows.
  // Live: polls the source and solves what it delivers (the newest frame, or all-missing once
  // it is stale) at the host's clock, right away: nothing runs between the poll and the solve.
  void update(double wall_seconds);
  // Live: blocks until a frame newer than the last solved one has arrived (true) or
  // `timeout_seconds` passed (false); update() then solves it. Headless renders wait with it.
  bool wait_for_live_frame(double timeout_seconds) {
    return source_->wait_for_frame(timeout_seconds);
  }
  // Live: the source's status (false for takes).
  bool live_status(LiveStatus& status) const { return source_->live_status(status); }
  // Takes: solves up to the frame shown at `time` (headless renders).
  void show_time(double time);
  // Solves done by the last update / show_time.
  size_t frames_solved() const { return frames_solved_; }
  size_t shown_frame() const { return live() ? 0 : playback_->shown_frame(); }
  // The shown frame as the solver prepared it (stabilised, jaw removed), rig marker order.
  const std::vector<float>& prepared_markers() const;
  // The profile's rest positions, rig marker order (the overlay's fixed reference).
  const std::vector<float>& rest_markers() const { return rest_markers_; }

 private:
  romface_gltf::RuntimeSkeleton skeleton_;
  FaceDriver driver_;
  std::unique_ptr<FrameSource> source_;
  std::string take_path_;
  std::unique_ptr<Timeline> timeline_;
  std::unique_ptr<TakePlayback> playback_;
  std::vector<float> rest_markers_;
  std::vector<float> live_markers_;
  std::vector<float> live_prepared_;
  size_t frames_solved_ = 0;
};

}  // namespace romface_viewer
