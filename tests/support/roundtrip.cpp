#include "roundtrip.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "errors.h"
#include "gltf_model.h"
#include "json_input.h"
#include "mapping_suggest.h"
#include "profile_build.h"
#include "profile_cleaning.h"
#include "roundtrip_skin.h"
#include "runtime_skeleton.h"
#include "skeleton_pose.h"

namespace romface_roundtrip {
namespace {

namespace gltf = romface_gltf;
namespace pipeline = romface::pipeline;
namespace tools = romface::tools;

struct Inputs {
  gltf::GltfModel model;
  nlohmann::json mapping;
  pipeline::LoadedProfile bundled;
  std::string mapping_path;
};

Inputs load_inputs(const RoundTripOptions& options) {
  const std::string dir =
      options.sample_data_dir.empty() ? "samples/data" : options.sample_data_dir;
  Inputs in;
  std::string error;
  if (!gltf::load_gltf_model(dir + "/makehuman/makehuman_head_default_rig.glb", in.model, error))
    throw std::runtime_error(error);
  in.mapping_path = dir + "/animface-makehuman.mapping.json";
  in.mapping = pipeline::read_json_file(in.mapping_path);
  in.bundled = pipeline::load_profile(dir + "/animface.profile.json");
  return in;
}

// The nearest vertex of the skin to `p` as a SkinPoint.
SkinPoint nearest_vertex(const gltf::SkinnedMesh& mesh, const glm::dvec3& p) {
  size_t best = 0;
  for (size_t v = 1; v < mesh.positions.size(); ++v)
    if (glm::length(glm::dvec3(mesh.positions[v]) - p) <
        glm::length(glm::dvec3(mesh.positions[best]) - p))
      best = v;
  return vertex_point(mesh, best);
}

RoundTripScene make_scene(const Inputs& in, bool to_vertex, std::vector<SkinPoint>& points) {
  RoundTripScene scene;
  for (const gltf::Joint& joint : in.model.joints) scene.joint_names.push_back(joint.name);
  const romface_profile* profile = in.bundled.runtime.get();
  const std::vector<glm::dvec3> registered =
      pipeline::register_profile_markers(in.model, profile, pipeline::SuggestOptions{});
  double sum = 0.0;
  for (size_t m = 0; m < registered.size(); ++m) {
    SkinPoint point = to_vertex ? nearest_vertex(in.model.mesh, registered[m])
                                : attach_to_skin(in.model.mesh, registered[m]);
    std::vector<std::pair<double, int>> order;
    for (size_t k = 0; k < point.joints.size(); ++k)
      order.emplace_back(-point.weights[k], point.joints[k]);
    std::sort(order.begin(), order.end());
    for (size_t k = 0; k < order.size(); ++k)
      point.weights[k] = -order[k].first, point.joints[k] = order[k].second;
    SkinAttachment a;
    a.marker = romface_profile_marker_name(profile, m);
    a.registered = registered[m];
    a.rest = point.rest;
    a.distance = glm::length(point.rest - registered[m]);
    a.joints = point.joints;
    a.weights = point.weights;
    for (int joint : point.joints) a.bones.push_back(in.model.joints[size_t(joint)].name);
    sum += a.distance * a.distance;
    scene.attachments.push_back(a);
    points.push_back(point);
  }
  scene.fit_rms_m = std::sqrt(sum / double(registered.size()));
  return scene;
}

// Model -> capture: the inverse of capture_to_model (model[j] = sign_j * capture[source_j] *
// scale).
struct CaptureAxes {
  int source[3] = {0, 1, 2};
  double sign[3] = {1, 1, 1};
  double scale = 0.001;
  glm::dvec3 capture_of(const glm::dvec3& model) const {
    glm::dvec3 c(0.0);
    for (int j = 0; j < 3; ++j) c[source[j]] = sign[j] * model[j] / scale;
    return c;
  }
};

CaptureAxes capture_axes(const nlohmann::json& mapping, const romface_profile* profile) {
  CaptureAxes axes;
  axes.scale = romface_profile_metres_per_unit(profile);
  const auto block = mapping.find("capture_to_model");
  if (block == mapping.end()) return axes;
  axes.scale = block->value("scale", axes.scale);
  if (!block->contains("axes")) return axes;
  for (int j = 0; j < 3; ++j) {
    std::string name = block->at("axes")[size_t(j)].get<std::string>();
    axes.sign[j] = name[0] == '-' ? -1.0 : 1.0;
    if (name[0] == '-' || name[0] == '+') name.erase(0, 1);
    axes.source[j] = name == "x" ? 0 : name == "y" ? 1 : 2;
  }
  return axes;
}

// The skin points under every frame's pose, in capture units; noise added with `seed`.
tools::Take virtual_capture(HeadPoser& head, const std::vector<ChannelSpec>& specs,
                            const std::vector<double>& values, const std::vector<SkinPoint>& points,
                            const RoundTripScene& scene, const CaptureAxes& axes,
                            const RoundTripOptions& options, uint64_t seed, tools::Take* clean) {
  const size_t frames = values.size() / specs.size(), markers = points.size();
  tools::Take take;
  take.resize(frames, markers);
  for (size_t m = 0; m < markers; ++m) take.marker_names[m] = scene.attachments[m].marker;
  take.data_rate_hz = take.camera_rate_hz = take.orig_data_rate_hz = options.rate_hz;
  take.orig_num_frames = take.header_num_frames = long(frames);
  take.header_num_markers = long(markers);
  if (clean) *clean = take;
  Random noise(seed);
  for (size_t f = 0; f < frames; ++f) {
    take.frame_numbers[f] = long(f) + 1;
    take.times[f] = double(f) / options.rate_hz;
    head.pose(pose_of_values(head, specs, &values[f * specs.size()]));
    for (size_t m = 0; m < markers; ++m) {
      const glm::dvec3 c = axes.capture_of(head.skin(points[m]));
      double* out = take.position(f, m);
      for (int j = 0; j < 3; ++j) out[j] = c[j] + options.noise_mm * noise.gaussian();
      if (clean) std::copy(&c[0], &c[0] + 3, clean->position(f, m));
    }
  }
  if (clean) clean->frame_numbers = take.frame_numbers, clean->times = take.times;
  return take;
}

pipeline::LoadedProfile profile_from_rom(tools::Take& rom, const Inputs& in,
                                         const RoundTripOptions& options, RoundTripResult& result) {
  tools::CleanSettings settings = pipeline::cleaning_of(in.bundled);
  if (!options.stable_markers.empty()) settings.stable = options.stable_markers;
  if (!options.stabilise) settings.stable.clear();
  settings.rest.first = 0;
  settings.rest.last = size_t(std::lround(options.rest_seconds * options.rate_hz)) - 1;
  pipeline::ProfileBuilder builder(settings, options.range, nullptr);
  builder.add_take(rom, "roundtrip_rom.trc");
  result.profile = builder.build(result.profile_warnings);
  pipeline::LoadedProfile out;
  out.path = "roundtrip_rom.profile.json";
  const std::string text = result.profile.dump();
  romface_load_desc desc{};
  desc.source_name = out.path.c_str();
  romface_profile* profile = nullptr;
  romface_error error;
  if (romface_profile_load_memory(text.data(), text.size(), &desc, &profile, &error) != ROMFACE_OK)
    throw std::runtime_error(error.message);
  out.runtime.reset(profile);
  out.json = nlohmann::json::parse(text);
  return out;
}

struct RigDeleter {
  void operator()(romface_mapping* m) const { romface_mapping_destroy(m); }
  void operator()(romface_rig* r) const { romface_rig_destroy(r); }
  void operator()(romface_solver* s) const { romface_solver_destroy(s); }
};

// The cleaned performance solved frame by frame as `bake` solves it: poses frames x bones. The
// time inside romface_solve and the fit's cost evaluations go to `r`.
std::vector<romface_transform> solve_performance(const tools::Take& take, const Inputs& in,
                                                 const nlohmann::json& mapping_json,
                                                 const pipeline::LoadedProfile& profile,
                                                 romface_method method, RoundTripResult& r) {
  const std::string text = mapping_json.dump();
  romface_load_desc desc{};
  desc.source_name = "animface-makehuman.mapping.json (round trip)";
  romface_error error;
  romface_mapping* mapping_raw = nullptr;
  if (romface_mapping_load_memory(text.data(), text.size(), &desc, &mapping_raw, &error) !=
      ROMFACE_OK)
    throw std::runtime_error(error.message);
  std::unique_ptr<romface_mapping, RigDeleter> mapping(mapping_raw);
  const gltf::RuntimeSkeleton skeleton(in.model);
  romface_rig* rig_raw = nullptr;
  if (romface_rig_create(profile.runtime.get(), mapping.get(), &skeleton.desc(), nullptr, &rig_raw,
                         &error) != ROMFACE_OK)
    throw std::runtime_error(error.message);
  std::unique_ptr<romface_rig, RigDeleter> rig(rig_raw);
  romface_solver_desc solver_desc = romface_default_solver_desc();
  solver_desc.method = method;
  romface_solver* solver_raw = nullptr;
  if (romface_solver_create(rig.get(), &solver_desc, &solver_raw, &error) != ROMFACE_OK)
    throw std::runtime_error(error.message);
  std::unique_ptr<romface_solver, RigDeleter> solver(solver_raw);

  const size_t markers = romface_rig_marker_count(rig.get());
  const size_t bones = romface_rig_bone_count(rig.get());
  std::vector<int> take_marker(markers, -1);
  for (size_t m = 0; m < markers; ++m) {
    const auto found = take.find_marker(romface_rig_marker_name(rig.get(), m));
    if (found) take_marker[m] = int(*found);
  }
  std::vector<float> frame(markers * 3);
  std::vector<romface_transform> poses(take.frame_count() * bones);
  double solve_seconds = 0.0;
  size_t evaluations = 0;
  for (size_t f = 0; f < take.frame_count(); ++f) {
    for (size_t m = 0; m < markers; ++m)
      for (int j = 0; j < 3; ++j)
        frame[m * 3 + size_t(j)] =
            take_marker[m] < 0 ? std::nanf("") : float(take.position(f, size_t(take_marker[m]))[j]);
    const romface_frame input = {frame.data(), markers, take.times[f], ROMFACE_FRAME_CLEANED};
    const auto start = std::chrono::steady_clock::now();
    const romface_result solved = romface_solve(solver.get(), &input, &poses[f * bones], bones);
    solve_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    romface_frame_info info{};
    romface_solver_frame_info(solver.get(), &info);
    evaluations += info.fit_iterations;
    if (solved != ROMFACE_OK)
      throw std::runtime_error("round trip: frame " + std::to_string(f + 1) + ": " +
                               romface_result_string(solved));
  }
  const double frames = double(std::max<size_t>(take.frame_count(), 1));
  r.solve_us_per_frame = 1e6 * solve_seconds / frames;
  r.fit_evaluations_per_frame = double(evaluations) / frames;
  return poses;
}

double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  const size_t k = std::min(values.size() - 1, size_t(p * double(values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + long(k), values.end());
  return values[k];
}

double pearson(const double* a, const double* b, size_t n, size_t stride) {
  double ma = 0, mb = 0;
  for (size_t i = 0; i < n; ++i) ma += a[i * stride], mb += b[i * stride];
  ma /= double(n), mb /= double(n);
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < n; ++i) {
    const double da = a[i * stride] - ma, db = b[i * stride] - mb;
    sab += da * db, saa += da * da, sbb += db * db;
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

void bone_metrics(RoundTripResult& r) {
  const size_t n = r.specs.size(), frames = r.frames;
  std::vector<double> all;
  double all_sq = 0.0;
  for (size_t s = 0; s < n; ++s) {
    ChannelError e;
    e.spec = r.specs[s];
    const double range = e.spec.max - e.spec.min;
    std::vector<double> errors(frames);
    double sq = 0, true_sq = 0;
    for (size_t f = 0; f < frames; ++f) {
      const double solved = r.solved[f * n + s], truth = r.truth[f * n + s];
      errors[f] = 100.0 * std::fabs(solved - truth) / range;
      sq += errors[f] * errors[f];
      true_sq += (100.0 * truth / range) * (100.0 * truth / range);
      const double tolerance = 1e-5 * range;
      if (solved < e.spec.min - tolerance || solved > e.spec.max + tolerance) ++r.limit_violations;
    }
    e.rms_pct = std::sqrt(sq / double(frames));
    e.true_rms_pct = std::sqrt(true_sq / double(frames));
    e.p99_pct = percentile(errors, 0.99);
    e.correlation = pearson(&r.solved[s], &r.truth[s], frames, n);
    all.insert(all.end(), errors.begin(), errors.end());
    all_sq += sq;
    if (r.bones.empty() || r.bones.back().bone != e.spec.bone) {
      r.bones.emplace_back();
      r.bones.back().bone = e.spec.bone;
    }
    r.bones.back().channels.push_back(s);
    r.channels.push_back(e);
  }
  for (BoneError& b : r.bones) {
    std::vector<double> errors;
    double sq = 0, correlation = 0;
    for (size_t s : b.channels) {
      for (size_t f = 0; f < frames; ++f) {
        const ChannelSpec& spec = r.specs[s];
        const double solved = r.solved[f * n + s], tolerance = 1e-5 * (spec.max - spec.min);
        errors.push_back(100.0 * std::fabs(solved - r.truth[f * n + s]) / (spec.max - spec.min));
        sq += errors.back() * errors.back();
        if (solved < spec.min - tolerance || solved > spec.max + tolerance) ++b.limit_violations;
      }
      correlation += r.channels[s].correlation;
    }
    b.rms_pct = std::sqrt(sq / double(errors.size()));
    b.p99_pct = percentile(errors, 0.99);
    b.correlation = correlation / double(b.channels.size());
  }
  r.bones_rms_pct = std::sqrt(all_sq / double(all.size()));
  r.bones_p99_pct = percentile(all, 0.99);
}

// Skin error over the face's vertices (weight on a driven bone), histogram p99 (1 um bins).
void skin_metrics(HeadPoser& head, const gltf::SkinnedMesh& mesh, RoundTripResult& r) {
  std::vector<char> driven(head.joint_count(), 0);
  for (const ChannelSpec& s : r.specs) driven[size_t(s.joint)] = 1;
  std::vector<SkinPoint> face;
  for (size_t v = 0; v < mesh.positions.size(); ++v) {
    const SkinPoint point = vertex_point(mesh, v);
    for (int joint : point.joints)
      if (driven[size_t(joint)]) {
        face.push_back(point);
        break;
      }
  }
  r.face_vertex_count = face.size();
  const size_t n = r.specs.size();
  std::vector<glm::dvec3> truth(face.size());
  std::vector<size_t> histogram(100000, 0);
  double sq = 0, motion_sq = 0;
  for (size_t f = 0; f < r.frames; ++f) {
    head.pose(pose_of_values(head, r.specs, &r.truth[f * n]));
    for (size_t v = 0; v < face.size(); ++v) {
      truth[v] = head.skin(face[v]);
      motion_sq += glm::dot(truth[v] - face[v].rest, truth[v] - face[v].rest) * 1e6;
    }
    head.pose(pose_of_values(head, r.specs, &r.solved[f * n]));
    for (size_t v = 0; v < face.size(); ++v) {
      const double e = glm::length(head.skin(face[v]) - truth[v]) * 1e3;
      sq += e * e;
      ++histogram[std::min(histogram.size() - 1, size_t(e * 1000.0))];
    }
  }
  const double samples = double(face.size() * r.frames);
  r.skin_rms_mm = std::sqrt(sq / samples);
  r.skin_true_motion_rms_mm = std::sqrt(motion_sq / samples);
  size_t count = 0;
  for (size_t bin = 0; bin < histogram.size(); ++bin)
    if ((count += histogram[bin]) >= size_t(0.99 * samples)) {
      r.skin_p99_mm = (double(bin) + 0.5) / 1000.0;
      break;
    }
}

// The harness's checks: LBS at rest, against the tools' poser, the ROM take's reach.
void self_checks(HeadPoser& head, const gltf::GltfModel& model,
                 const std::vector<SkinPoint>& points, const std::vector<double>& rom,
                 RoundTripResult& r) {
  head.pose(head.rest());
  for (const SkinPoint& p : points)
    r.rest_lbs_error_m = std::max(r.rest_lbs_error_m, glm::length(head.skin(p) - p.rest));
  gltf::SkeletonPoser poser;
  std::string error;
  if (!poser.create(model, error)) throw std::runtime_error(error);
  const size_t n = r.specs.size();
  for (size_t f = 0; f < r.frames; f += std::max<size_t>(1, r.frames / 5)) {
    const std::vector<DoubleTransform> locals = pose_of_values(head, r.specs, &r.truth[f * n]);
    head.pose(locals);
    std::vector<gltf::LocalTransform> floats(locals.size());
    for (size_t j = 0; j < locals.size(); ++j) {
      floats[j].translation = glm::vec3(locals[j].translation);
      floats[j].rotation = glm::quat(locals[j].rotation);
      floats[j].scale = glm::vec3(locals[j].scale);
    }
    poser.pose(floats.data(), floats.size());
    for (size_t v = 0; v < model.mesh.positions.size(); ++v) {
      const SkinPoint point = vertex_point(model.mesh, v);
      glm::vec3 skinned(0.0f);
      for (size_t k = 0; k < point.joints.size(); ++k)
        skinned +=
            float(point.weights[k]) * glm::vec3(poser.skinning_matrices()[size_t(point.joints[k])] *
                                                glm::vec4(model.mesh.positions[v], 1.0f));
      r.lbs_vs_poser_error_m =
          std::max(r.lbs_vs_poser_error_m, glm::length(glm::dvec3(skinned) - head.skin(point)));
    }
  }
  r.rom_reach_min = 1e300;
  for (size_t s = 0; s < n; ++s) {
    double top = 0, bottom = 0;
    for (size_t f = 0; f < rom.size() / n; ++f)
      top = std::max(top, rom[f * n + s]), bottom = std::min(bottom, rom[f * n + s]);
    if (r.specs[s].max > 0) r.rom_reach_min = std::min(r.rom_reach_min, top / r.specs[s].max);
    if (r.specs[s].min < 0) r.rom_reach_min = std::min(r.rom_reach_min, bottom / r.specs[s].min);
  }
}

void capture_checks(const tools::Take& rom_clean, const tools::Take& perf_clean,
                    const pipeline::LoadedProfile& bundled, RoundTripResult& r) {
  for (const nlohmann::ordered_json& m : r.profile.at("markers")) {
    const size_t index = *rom_clean.find_marker(m.at("name").get<std::string>());
    for (int j = 0; j < 3; ++j)
      r.profile_rest_error_mm = std::max(
          r.profile_rest_error_mm,
          std::fabs(m.at("rest")[size_t(j)].get<double>() - rom_clean.position(0, index)[j]));
  }
  const auto stable = bundled.json.find("stabilisation");
  if (stable == bundled.json.end()) return;
  for (const nlohmann::json& name : stable->at("markers")) {
    const size_t index = *rom_clean.find_marker(name.get<std::string>());
    double most = 0.0;
    for (const tools::Take* take : {&rom_clean, &perf_clean})
      for (size_t f = 0; f < take->frame_count(); ++f) {
        const double* p = take->position(f, index);
        const double* rest = rom_clean.position(0, index);
        most = std::max(most, std::sqrt((p[0] - rest[0]) * (p[0] - rest[0]) +
                                        (p[1] - rest[1]) * (p[1] - rest[1]) +
                                        (p[2] - rest[2]) * (p[2] - rest[2])));
      }
    r.stable_motion_mm.emplace_back(name.get<std::string>(), most);
  }
}

RoundTripResult run(const RoundTripOptions& options) {
  const Inputs in = load_inputs(options);
  RoundTripResult r;
  std::vector<SkinPoint> points;
  r.scene = make_scene(in, options.attach_to_vertex, points);
  nlohmann::json mapping = in.mapping;
  if (options.edit_mapping) options.edit_mapping(mapping, r.scene);
  r.specs = driven_channels(mapping, in.model);
  HeadPoser head(in.model);
  r.truth = performance_values(head, r.specs, mapping, options, r.performance_contact_shortfall);
  r.frames = r.truth.size() / r.specs.size();
  const std::vector<double> rom = rom_values(r.specs, options);

  const CaptureAxes axes = capture_axes(mapping, in.bundled.runtime.get());
  tools::Take rom_clean, perf_clean;
  tools::Take rom_take = virtual_capture(head, r.specs, rom, points, r.scene, axes, options,
                                         options.seed + 1, &rom_clean);
  tools::Take performance = virtual_capture(head, r.specs, r.truth, points, r.scene, axes, options,
                                            options.seed + 2, &perf_clean);
  const pipeline::LoadedProfile profile = profile_from_rom(rom_take, in, options, r);
  capture_checks(rom_clean, perf_clean, in.bundled, r);

  if (options.corrupt_performance) options.corrupt_performance(performance);
  pipeline::clean_take_like_profile(performance, "roundtrip_performance.trc", profile);
  if (options.corrupt_cleaned) options.corrupt_cleaned(performance);
  const std::vector<romface_transform> poses =
      solve_performance(performance, in, mapping, profile, options.method, r);
  const size_t bones = in.model.joints.size();
  r.solved.resize(r.truth.size());
  for (size_t f = 0; f < r.frames; ++f)
    values_of_pose(head, r.specs, &poses[f * bones], &r.solved[f * r.specs.size()]);
  bone_metrics(r);
  skin_metrics(head, in.model.mesh, r);
  self_checks(head, in.model, points, rom, r);
  return r;
}

}  // namespace

void add_skin_attachments(nlohmann::json& mapping, const RoundTripScene& scene) {
  nlohmann::json markers = nlohmann::json::array();
  for (const SkinAttachment& a : scene.attachments) {
    nlohmann::json weights = nlohmann::json::object();
    for (size_t k = 0; k < a.bones.size(); ++k) weights[a.bones[k]] = a.weights[k];
    markers.push_back({{"marker", a.marker},
                       {"position", {a.rest.x, a.rest.y, a.rest.z}},
                       {"weights", weights},
                       {"distance", a.distance}});
  }
  mapping["attachments"] = {
      {"_comment", "the round trip's skin points (tests/support/roundtrip.h)"},
      {"fit_rms", scene.fit_rms_m},
      {"markers", markers}};
}

void swap_markers(tools::Take& take, const std::string& a, const std::string& b, size_t first_frame,
                  size_t frame_count) {
  const auto ia = take.find_marker(a), ib = take.find_marker(b);
  if (!ia || !ib) throw std::runtime_error("swap_markers: no marker " + (ia ? b : a));
  for (size_t f = first_frame; f < std::min(take.frame_count(), first_frame + frame_count); ++f)
    std::swap_ranges(take.position(f, *ia), take.position(f, *ia) + 3, take.position(f, *ib));
}

void offset_marker(tools::Take& take, const std::string& marker, const glm::dvec3& offset,
                   size_t first_frame, size_t frame_count) {
  const auto index = take.find_marker(marker);
  if (!index) throw std::runtime_error("offset_marker: no marker " + marker);
  for (size_t f = first_frame; f < std::min(take.frame_count(), first_frame + frame_count); ++f)
    for (int j = 0; j < 3; ++j) take.position(f, *index)[j] += offset[j];
}

RoundTripResult run_round_trip(const RoundTripOptions& options) {
  try {
    return run(options);
  } catch (const romface::pipeline::DataError& e) {
    throw std::runtime_error("round trip: " + e.message);
  } catch (const romface::pipeline::UsageError& e) {
    throw std::runtime_error("round trip: " + e.message);
  }
}

std::string format_result(const RoundTripResult& r, const std::string& method_name) {
  std::ostringstream out;
  char line[256];
  std::snprintf(line, sizeof line, "method %s: %zu frames, %zu driven channels, %zu bones\n",
                method_name.c_str(), r.frames, r.channels.size(), r.bones.size());
  out << line;
  std::snprintf(line, sizeof line, "  %-22s %8s %8s %7s %9s\n", "channel", "rms %", "p99 %", "corr",
                "motion %");
  out << line;
  for (const ChannelError& c : r.channels) {
    std::snprintf(line, sizeof line, "  %-22s %8.2f %8.2f %7.3f %9.2f\n", c.spec.label().c_str(),
                  c.rms_pct, c.p99_pct, c.correlation, c.true_rms_pct);
    out << line;
  }
  std::snprintf(line, sizeof line, "  %-22s %8s %8s %7s %9s\n", "bone", "rms %", "p99 %", "corr",
                "outside");
  out << line;
  for (const BoneError& b : r.bones) {
    std::snprintf(line, sizeof line, "  %-22s %8.2f %8.2f %7.3f %9zu\n", b.bone.c_str(), b.rms_pct,
                  b.p99_pct, b.correlation, b.limit_violations);
    out << line;
  }
  std::snprintf(
      line, sizeof line,
      "  all bones: %.2f %% RMS, %.2f %% p99 of range; %zu channel-frames outside limits\n",
      r.bones_rms_pct, r.bones_p99_pct, r.limit_violations);
  out << line;
  std::snprintf(line, sizeof line,
                "  skin (%zu face vertices): %.3f mm RMS, %.3f mm p99; true motion %.3f mm RMS\n",
                r.face_vertex_count, r.skin_rms_mm, r.skin_p99_mm, r.skin_true_motion_rms_mm);
  out << line;
  return out.str();
}

}  // namespace romface_roundtrip
