// Recording live marker frames into a take, whatever they come from (romface's UDP stream,
// NatNet, a test). The source hands over each frame it accepts; the recorder keeps the take
// evenly sampled and counts what was missing.
//
// Usage:
//   romface::tools::LiveRecorder recorder;
//   std::string error;
//   if (!recorder.begin(names, "mm", 60.0, error)) ...     // once the source knows its markers
//   recorder.reserve(expected_frames);                      // optional: one allocation up front
//   for (each frame the source delivers)
//     recorder.add(frame_number, timestamp_seconds, xyz);   // names.size() * 3 floats
//   tools::Take take;
//   if (!recorder.finish(take, error)) ...                  // the recording, moved out
//
// Rules:
// - Frame numbers must increase. A frame whose number is <= the last recorded one is dropped and
//   counted in out_of_order (a live take never goes back in time).
// - Frame numbers skipped between two recorded frames are gaps: one all-missing (NaN) frame is
//   inserted per skipped number, so the take stays evenly sampled. `gaps` counts the inserted
//   frames, `gap_events` the holes (recording 1, 2, 5, 9 gives gaps 5, gap_events 2).
//   A hole longer than max_gap_frames() is refused (kGapTooLong): a bogus frame number must not
//   allocate gigabytes; the frame is dropped and nothing changes.
// - A marker with any non-finite coordinate is missing: all three are stored as NaN, and the
//   sample is counted in `occluded` (inserted gap frames are not counted there).
// - A timestamp that is not finite, beyond +-2^32 s or before the last recorded frame's drops the
//   frame (kBadTimestamp): a take's times never go back (every take reader refuses that).
// - The take's frame numbers are 1-based from the first recorded frame (its number N0 becomes 1,
//   N0 + k becomes 1 + k); times are seconds since the first frame's timestamp. An inserted frame
//   gets its time by linear interpolation between the recorded frames around it by frame number
//   (which is k / rate whenever the timestamps keep time with the rate).
// - data_rate_hz (and camera_rate_hz) is the nominal rate given to begin() when > 0. Otherwise it
//   is estimated: 1 / the median over consecutive recorded frames of (timestamp difference /
//   frame-number difference), so a gap or one late timestamp does not skew it. finish() refuses
//   a recording with no nominal rate and fewer than 2 frames, or whose timestamps do not advance.
// - Positions stay in the units given to begin(); tools::convert_units (take.h) rescales.
//
// Memory: positions are appended to the take being built (doubles, in a huge-page BigVector); one
// double per frame for the per-frame intervals. reserve() makes steady-state add() allocation
// free. Not thread-safe: one recorder per thread; the source's thread calls add().
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "take.h"

namespace romface::tools {

struct LiveRecorderCounters {
  uint64_t recorded = 0;        // frames given to add() and kept (the take has these + gaps rows)
  uint64_t gaps = 0;            // all-missing frames inserted for skipped frame numbers
  uint64_t gap_events = 0;      // holes in the frame numbers (each adds >= 1 to gaps)
  uint64_t occluded = 0;        // missing marker samples in recorded frames (NaN coordinates)
  uint64_t out_of_order = 0;    // frames dropped: number <= the last recorded one
  uint64_t bad_timestamps = 0;  // frames dropped: timestamp not finite, too large or going back
  uint64_t gaps_too_long = 0;   // frames dropped: more than max_gap_frames() numbers skipped
};

class LiveRecorder {
 public:
  enum AddResult { kRecorded, kOutOfOrder, kBadTimestamp, kGapTooLong };

  // Default cap on one hole: 100,000 frames (13.9 minutes at 120 Hz).
  static constexpr uint64_t kDefaultMaxGapFrames = 100000;

  // Starts a recording (forgetting any previous one, counters too). `units`: "mm", "cm" or "m"
  // (parse_unit's spellings). `nominal_rate_hz`: the source's frame rate, 0 = unknown (then
  // estimated from the timestamps). False with `error` for no markers, an empty or duplicate
  // name, unknown units, or a negative or non-finite rate; the recorder is then not recording.
  bool begin(std::vector<std::string> marker_names, LengthUnit units, double nominal_rate_hz,
             std::string& error);
  bool begin(std::vector<std::string> marker_names, std::string_view units, double nominal_rate_hz,
             std::string& error);

  // Capacity for `frames` rows (gap rows included) so that add() does not allocate.
  void reserve(std::size_t frames);
  void set_max_gap_frames(uint64_t frames) { max_gap_frames_ = frames; }
  uint64_t max_gap_frames() const { return max_gap_frames_; }

  // One frame: `xyz` holds marker_count() * 3 floats in begin()'s order (NaN = missing); not
  // NULL. Must be recording (begin() succeeded, finish() not called yet): asserted.
  AddResult add(uint64_t frame_number, double timestamp_seconds, const float* xyz);

  bool recording() const { return recording_; }
  std::size_t marker_count() const { return take_.marker_names.size(); }
  const std::vector<std::string>& marker_names() const { return take_.marker_names; }
  LengthUnit units() const { return take_.units; }
  double nominal_rate_hz() const { return nominal_rate_hz_; }
  const LiveRecorderCounters& counters() const { return counters_; }
  // Rows so far (recorded + gaps).
  std::size_t frame_count() const { return take_.frame_numbers.size(); }
  // Seconds from the first to the last recorded frame's timestamp (0 before two frames).
  double seconds() const;
  // The source frame number and timestamp of the last recorded frame (0 before any).
  uint64_t last_frame_number() const { return last_number_; }
  // 1 / median interval per frame so far; 0 before two frames or if they do not advance.
  double estimated_rate_hz() const;

  // Ends the recording and moves it into `take` (format trc, source_name empty, rates as above,
  // orig_* set for the recorded frames). False with `error` if nothing was recorded ("no frames
  // recorded"), if there is no nominal rate and fewer than 2 frames, or if the timestamps do not
  // advance; the recording is then discarded too. Not recording afterwards.
  bool finish(Take& take, std::string& error);

 private:
  bool recording_ = false;
  Take take_;
  double nominal_rate_hz_ = 0.0;
  uint64_t max_gap_frames_ = kDefaultMaxGapFrames;
  LiveRecorderCounters counters_;
  uint64_t first_number_ = 0;
  uint64_t last_number_ = 0;
  double first_timestamp_ = 0.0;
  double last_timestamp_ = 0.0;
  std::vector<double> intervals_;  // seconds per frame between consecutive recorded frames
  mutable std::vector<double> scratch_;
};

}  // namespace romface::tools
