// Hosts the runtime as an engine would, through its public C API only: loads the profile and
// the mapping, binds them to the model's skeleton (one rig), and keeps one solver per face
// (face 0 is the main one, face 1 the comparison shown beside it). Every face solves every
// frame, so switching the comparison on shows a solver with the same history.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <romface/romface.h>

namespace romface_viewer {

constexpr size_t kFaceCount = 2;

struct Face {
  romface_solver* solver = nullptr;
  romface_method method = ROMFACE_METHOD_DEFAULT;
  std::vector<romface_transform> poses;  // rig bone order = skin joint order
  std::vector<float> clamped;            // per bone: 1 if a limit was hit this frame, else 0
  romface_frame_info info{};
  double solve_nanoseconds = 0.0;        // of the last solve
  double total_solve_nanoseconds = 0.0;  // since creation
  size_t solves = 0;
};

class FaceDriver {
 public:
  FaceDriver() = default;
  FaceDriver(const FaceDriver&) = delete;
  FaceDriver& operator=(const FaceDriver&) = delete;
  ~FaceDriver();

  // Loads both files and creates the rig and the solvers (stabilisation on; live ROM refinement
  // when `refine`). On failure returns false with the runtime's message verbatim in `error`.
  bool create(const std::string& profile_path, const std::string& mapping_path,
              const romface_skeleton_desc& skeleton, romface_method method,
              romface_method compare_method, std::string& error, bool refine = false);

  // Binds a new mapping (JSON text; `source` names it in messages) or a new profile (a file)
  // to the same skeleton, with new solvers of the same methods: the mapping or profile the
  // viewer hot-reloads and the tuning panel edits. On failure nothing changes (the last good
  // rig keeps solving) and `error` has the runtime's message, file and JSON path included. A
  // profile must keep the markers of the one it replaces (the frame source is bound to them).
  bool rebuild_mapping(const std::string& mapping_text, const std::string& source,
                       std::string& error);
  bool rebuild_profile(const std::string& profile_path, std::string& error);
  const std::string& mapping_text() const { return mapping_text_; }
  // The solvers' One-Euro smoothing (a solver setting, not part of the mapping): new solvers.
  bool set_smoothing(const romface_smoothing_desc& smoothing, std::string& error);
  const romface_smoothing_desc& smoothing() const { return smoothing_; }

  const romface_rig* rig() const { return rig_; }
  const romface_profile* profile() const { return profile_; }
  size_t marker_count() const { return romface_rig_marker_count(rig_); }
  size_t bone_count() const { return romface_rig_bone_count(rig_); }

  // False (nothing changes) when the runtime refuses the method (solve without attachments).
  bool set_method(size_t face, romface_method method);
  // Method solve's pull toward rom, on every face (docs/method.md 4.9); false without attachments.
  bool set_solve_prior(float prior);
  float solve_prior() const;  // 0 without attachments
  // Forget every solver's history (the time jumped backwards).
  void reset();
  // Solves `markers` (marker_count() * 3 floats, rig order) for every face.
  void solve(const float* markers, double time, uint32_t flags);
  // The frame as the solver sees it after stabilisation and jaw removal (for the overlay).
  void prepare(const float* markers, uint32_t flags, float* out) const;

  const Face& face(size_t index) const { return faces_[index]; }

 private:
  // The rig and solvers for `profile` and the mapping `text`, swapped in on success.
  bool bind(romface_profile* profile, const std::string& text, const std::string& source,
            std::string& error);

  romface_profile* profile_ = nullptr;  // kept for romface_profile_prepare_frame
  romface_rig* rig_ = nullptr;
  Face faces_[kFaceCount];
  const romface_skeleton_desc* skeleton_ = nullptr;
  bool refine_ = false;
  romface_smoothing_desc smoothing_ = romface_default_solver_desc().smoothing;
  std::string mapping_text_;
  std::string mapping_source_;
};

// "default" maps to ROMFACE_METHOD_DEFAULT (the mapping's method per bone).
romface_method method_from_option(const std::string& name);
// What the UI calls a method: "rom", ..., "default (mapping)".
const char* method_label(romface_method method);

}  // namespace romface_viewer
