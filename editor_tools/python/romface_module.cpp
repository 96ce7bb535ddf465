// The romface Python module (docs/python.md): the C API and the tools' pipeline with NumPy
// arrays. Nothing is solved or read twice: a take is read by the tools' readers, a rig and its
// solver are the runtime's, and Solver.solve writes the runtime's transforms straight into the
// array it returns (romface_transform is 10 floats: translation xyz, rotation xyzw, scale xyz).
// This file: romface.Error, takes, profiles, mappings, rigs and solvers; module_profile.cpp
// reads takes and builds profiles, module_natnet.cpp is the NatNet client.
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "bake.h"
#include "errors.h"
#include "module.h"
#include "runtime_skeleton.h"

namespace romface_python {

static_assert(sizeof(romface_transform) == 10 * sizeof(float), "10 floats per bone");

namespace pipeline = romface::pipeline;
namespace tools = romface::tools;

py::object& error_type() {
  static py::object type;
  return type;
}

void raise_error(int code, const std::string& path, const std::string& message) {
  py::object error = error_type()(message);
  error.attr("code") = code;
  error.attr("path") = path;
  error.attr("message") = message;
  PyErr_SetObject(error_type().ptr(), error.ptr());
  throw py::error_already_set();
}

void raise_runtime(const romface_error& err) { raise_error(int(err.code), err.path, err.message); }

void warn(const std::string& message) {
  if (PyErr_WarnEx(PyExc_UserWarning, message.c_str(), 1) != 0) throw py::error_already_set();
}

py::array_t<float> float_array(const py::handle& value, const char* name, py::ssize_t ndim,
                               py::ssize_t last) {
  if (!py::isinstance<py::array>(value))
    throw py::type_error(std::string(name) + " must be a numpy array of float32");
  const py::array a = py::reinterpret_borrow<py::array>(value);
  if (!a.dtype().is(py::dtype::of<float>()))
    throw py::type_error(std::string(name) + " must be float32, not " +
                         std::string(py::str(a.dtype())));
  if (a.ndim() != ndim || (last > 0 && a.shape(ndim - 1) != last))
    throw py::value_error(std::string(name) + " must have " + std::to_string(ndim) + " dimensions" +
                          (last > 0 ? ", the last of " + std::to_string(last) : "") +
                          ", not shape " + std::string(py::str(value.attr("shape"))));
  if (!(a.flags() & py::array::c_style))
    throw py::value_error(std::string(name) + " must be C-contiguous (numpy.ascontiguousarray)");
  return py::reinterpret_borrow<py::array_t<float>>(a);
}

// ---- takes

py::array_t<float> PyTake::positions_for(const std::vector<std::string>& wanted) const {
  std::unordered_map<std::string, size_t> index;
  for (size_t i = 0; i < names.size(); ++i) index.emplace(names[i], i);
  const py::ssize_t frames = positions.shape(0), markers = positions.shape(1);
  py::array_t<float> out({frames, py::ssize_t(wanted.size()), py::ssize_t(3)});
  float* o = out.mutable_data();
  const float* in = positions.data();
  for (size_t w = 0; w < wanted.size(); ++w) {
    const auto it = index.find(wanted[w]);
    for (py::ssize_t f = 0; f < frames; ++f)
      for (int k = 0; k < 3; ++k)
        o[(size_t(f) * wanted.size() + w) * 3 + size_t(k)] =
            it == index.end() ? NAN
                              : in[(size_t(f) * size_t(markers) + it->second) * 3 + size_t(k)];
  }
  return out;
}

PyTake take_view(std::shared_ptr<const tools::Take> source, const std::string& path, bool cleaned) {
  const tools::Take& take = *source;
  PyTake out;
  out.source = std::move(source);
  out.path = path;
  out.cleaned = cleaned;
  out.names = take.marker_names;
  out.rate = take.data_rate_hz;
  out.units = take.units_text;
  const size_t frames = take.frame_count(), markers = take.marker_count();
  out.times = py::array_t<double>(py::ssize_t(frames));
  std::memcpy(out.times.mutable_data(), take.times.data(), sizeof(double) * frames);
  out.positions = py::array_t<float>({py::ssize_t(frames), py::ssize_t(markers), py::ssize_t(3)});
  float* p = out.positions.mutable_data();
  for (size_t i = 0; i < frames * markers * 3; ++i) p[i] = float(take.positions[i]);
  return out;
}

namespace {

// Writes the take as read (or as cleaned) by the path's extension (.trc, .c3d, .take),
// atomically.
void save_take(const PyTake& take, const std::string& path) {
  tools::TakeError error;
  tools::TakeWriteOptions options;
  options.cleaned = take.cleaned;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = tools::save_take(path, *take.source, error, options);
  }
  if (!ok) raise_error(0, path, error.to_string());
}

}  // namespace

// ---- profiles

namespace {

// `text` as a LoadedProfile named `label`: the runtime's object (its messages) and the JSON.
std::shared_ptr<pipeline::LoadedProfile> loaded_from_text(const std::string& text,
                                                          const std::string& label) {
  auto loaded = std::make_shared<pipeline::LoadedProfile>();
  loaded->path = label;
  romface_error err{};
  romface_profile* profile = nullptr;
  if (romface_profile_load_memory(text.data(), text.size(), nullptr, &profile, &err) != ROMFACE_OK)
    raise_runtime(err);
  loaded->runtime.reset(profile);
  loaded->json = nlohmann::json::parse(text);  // the runtime accepted it: strict JSON
  return loaded;
}

}  // namespace

PyProfile::PyProfile(const std::string& file) : path(file), label(file) {
  // As pipeline::load_profile loads it, keeping the runtime's code and JSON path for the error.
  auto out = std::make_shared<pipeline::LoadedProfile>();
  out->path = file;
  romface_error err{};
  romface_profile* profile = nullptr;
  if (romface_profile_load_file(file.c_str(), nullptr, &profile, &err) != ROMFACE_OK)
    raise_runtime(err);
  out->runtime.reset(profile);
  std::ifstream in(file, std::ios::binary);
  text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  out->json = nlohmann::json::parse(text);  // the runtime accepted it: strict JSON
  loaded = std::move(out);
}

PyProfile::PyProfile(std::string json_text, std::string name)
    : label(std::move(name)), text(std::move(json_text)) {
  loaded = loaded_from_text(text, label);
}

pipeline::LoadedProfile PyProfile::copy() const {
  std::shared_ptr<pipeline::LoadedProfile> fresh = loaded_from_text(text, label);
  return std::move(*fresh);
}

std::vector<std::string> PyProfile::marker_names() const {
  std::vector<std::string> names;
  for (size_t i = 0; i < romface_profile_marker_count(runtime()); ++i)
    names.emplace_back(romface_profile_marker_name(runtime(), i));
  return names;
}

void PyProfile::save(const std::string& file) {
  tools::TakeError error;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = tools::write_file_atomically(
        file,
        [this](const tools::ByteSink& sink, std::string&) {
          return sink(text.data(), text.size());
        },
        error);
  }
  if (!ok) raise_error(0, file, error.to_string());
  path = file;
}

namespace {

// The take cleaned exactly as `romface bake` cleans it before solving: the profile's "cleaning"
// block, its stabilisation and jaw hierarchy (solve it with cleaned=True).
PyTake clean(const PyTake& take, const PyProfile& profile) {
  auto cleaned = std::make_shared<tools::Take>(*take.source);
  try {
    py::gil_scoped_release release;
    pipeline::clean_take_like_profile(*cleaned, take.path, *profile.loaded);
  } catch (const pipeline::DataError& e) {
    raise_error(0, profile.label, e.message);
  }
  return take_view(std::move(cleaned), take.path, true);
}

// ---- mapping, rig, solver

struct PyMapping {
  std::string path;
  std::unique_ptr<romface_mapping, decltype(&romface_mapping_destroy)> m{nullptr,
                                                                         romface_mapping_destroy};
  explicit PyMapping(const std::string& file) : path(file) {
    romface_error err{};
    romface_mapping* out = nullptr;
    if (romface_mapping_load_file(file.c_str(), nullptr, &out, &err) != ROMFACE_OK)
      raise_runtime(err);
    m.reset(out);
  }
};

// A rig made from a model (the bake's own loading: its skin is the skeleton) or from a skeleton
// given as arrays; it keeps what it was made from alive.
struct PyRig {
  std::shared_ptr<pipeline::BakeRig> baked;  // from a model
  std::unique_ptr<romface_rig, decltype(&romface_rig_destroy)> own{nullptr, romface_rig_destroy};
  py::object profile, mapping;
  py::array_t<float> rest;  // bones x 10: the skeleton's rest local transforms
  const romface_rig* rig() const { return baked ? baked->rig.get() : own.get(); }
  size_t bones() const { return romface_rig_bone_count(rig()); }

  std::vector<std::string> bone_names() const {
    std::vector<std::string> names;
    for (size_t b = 0; b < bones(); ++b) names.emplace_back(romface_rig_bone_name(rig(), b));
    return names;
  }
  std::vector<std::string> marker_names() const {
    std::vector<std::string> names;
    for (size_t m = 0; m < romface_rig_marker_count(rig()); ++m)
      names.emplace_back(romface_rig_marker_name(rig(), m));
    return names;
  }
  std::vector<int32_t> parents() const {
    std::vector<int32_t> out;
    for (size_t b = 0; b < bones(); ++b) out.push_back(romface_rig_bone_parent(rig(), b));
    return out;
  }
  std::vector<bool> driven() const {
    std::vector<bool> out;
    for (size_t b = 0; b < bones(); ++b) out.push_back(romface_rig_bone_is_driven(rig(), b) != 0);
    return out;
  }
};

// A read-only copy of `count` transforms as a bones x 10 float32 array.
py::array_t<float> transforms_array(const romface_transform* transforms, size_t count) {
  py::array_t<float> out({py::ssize_t(count), py::ssize_t(10)});
  std::memcpy(out.mutable_data(), transforms, sizeof(romface_transform) * count);
  out.attr("setflags")(py::arg("write") = false);
  return out;
}

std::shared_ptr<PyRig> rig_from_model(py::object profile, py::object mapping,
                                      const std::string& model) {
  auto rig = std::make_shared<PyRig>();
  const PyProfile& p = profile.cast<const PyProfile&>();
  pipeline::BakeSettings settings;
  settings.profile_path = p.path;
  settings.mapping_path = mapping.cast<const PyMapping&>().path;
  settings.model_path = model;
  try {
    rig->baked = std::make_shared<pipeline::BakeRig>(pipeline::load_bake_rig(settings, p.copy()));
  } catch (const pipeline::DataError& e) {
    raise_error(0, model, e.message);
  }
  const romface_gltf::RuntimeSkeleton skeleton(rig->baked->model);
  rig->rest = transforms_array(skeleton.desc().rest_pose, skeleton.desc().bone_count);
  rig->profile = profile;
  rig->mapping = mapping;
  return rig;
}

std::shared_ptr<PyRig> rig_from_skeleton(py::object profile, py::object mapping,
                                         const std::vector<std::string>& names,
                                         const std::vector<int32_t>& parents,
                                         const py::handle& rest) {
  const py::array_t<float> rest_array = float_array(rest, "rest", 2, 10);
  if (parents.size() != names.size() || size_t(rest_array.shape(0)) != names.size())
    throw py::value_error("names, parents and rest must have one entry per bone (" +
                          std::to_string(names.size()) + " names, " +
                          std::to_string(parents.size()) + " parents, " +
                          std::to_string(rest_array.shape(0)) + " rest transforms)");
  std::vector<const char*> name_ptrs;
  for (const std::string& n : names) name_ptrs.push_back(n.c_str());
  const auto* rest_transforms = reinterpret_cast<const romface_transform*>(rest_array.data());
  const romface_skeleton_desc skeleton{names.size(), name_ptrs.data(), parents.data(),
                                       rest_transforms};
  auto rig = std::make_shared<PyRig>();
  romface_error err{};
  romface_rig* r = nullptr;
  if (romface_rig_create(profile.cast<const PyProfile&>().runtime(),
                         mapping.cast<const PyMapping&>().m.get(), &skeleton, nullptr, &r,
                         &err) != ROMFACE_OK)
    raise_runtime(err);
  rig->own.reset(r);
  rig->rest = transforms_array(rest_transforms, names.size());
  rig->profile = profile;
  rig->mapping = mapping;
  return rig;
}

struct PySolver {
  std::shared_ptr<PyRig> rig;
  std::unique_ptr<romface_solver, decltype(&romface_solver_destroy)> s{nullptr,
                                                                       romface_solver_destroy};

  PySolver(std::shared_ptr<PyRig> r, const std::string& method, bool smoothing, bool refine)
      : rig(std::move(r)) {
    romface_solver_desc desc = romface_default_solver_desc();
    desc.method = romface_method_from_name(method.c_str());
    if (desc.method == ROMFACE_METHOD_COUNT_)
      throw py::value_error("method \"" + method + "\" is none of the runtime's methods");
    desc.smoothing.enabled = smoothing ? 1 : 0;
    desc.refine.enabled = refine ? 1 : 0;
    romface_error err{};
    romface_solver* solver = nullptr;
    if (romface_solver_create(rig->rig(), &desc, &solver, &err) != ROMFACE_OK) raise_runtime(err);
    s.reset(solver);
  }

  size_t markers() const { return romface_rig_marker_count(rig->rig()); }
  size_t bones() const { return romface_rig_bone_count(rig->rig()); }

  // Every frame of `positions` (frames x rig markers x 3, float32) at `times` (seconds): frames x
  // bones x 10, written by the runtime in place, rotations normalised as the bake's keys when
  // `normalize`; with `status` also frames x bones of status bits. The interpreter lock is
  // released meanwhile.
  py::object solve(const py::handle& positions_in, const py::handle& times_in, bool cleaned,
                   bool status, bool normalize) {
    const py::array_t<float> positions = float_array(positions_in, "positions", 3, 3);
    const auto times =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(times_in);
    if (!times || times.ndim() != 1) throw py::value_error("times must be one-dimensional");
    const size_t frames = size_t(positions.shape(0)), n = bones();
    if (size_t(positions.shape(1)) != markers())
      throw py::value_error("positions must have the rig's " + std::to_string(markers()) +
                            " markers (rig.marker_names) as its second dimension, not " +
                            std::to_string(positions.shape(1)));
    if (size_t(times.shape(0)) != frames)
      throw py::value_error("times must have one entry per frame (" + std::to_string(frames) +
                            "), not " + std::to_string(times.shape(0)));
    py::array_t<float> out({py::ssize_t(frames), py::ssize_t(n), py::ssize_t(10)});
    py::array_t<uint32_t> bits({py::ssize_t(status ? frames : 0), py::ssize_t(n)});
    romface_transform* poses = reinterpret_cast<romface_transform*>(out.mutable_data());
    uint32_t* bit = bits.mutable_data();
    const float* p = positions.data();
    const double* t = times.data();
    romface_result failed = ROMFACE_OK;
    size_t at = 0;
    {
      py::gil_scoped_release release;
      const uint32_t flags = cleaned ? ROMFACE_FRAME_CLEANED : ROMFACE_FRAME_RAW;
      for (; at < frames && failed == ROMFACE_OK; ++at) {
        const romface_frame frame{p + at * markers() * 3, markers(), t[at], flags};
        romface_transform* pose = poses + at * n;
        failed = romface_solve(s.get(), &frame, pose, n);
        if (normalize)
          for (size_t b = 0; b < n; ++b) pipeline::key_rotation(pose[b].rotation, pose[b].rotation);
        if (status)
          std::memcpy(bit + at * n, romface_solver_bone_status(s.get()), sizeof(uint32_t) * n);
      }
    }
    if (failed != ROMFACE_OK)
      raise_error(int(failed), "frame " + std::to_string(at - 1),
                  std::string("romface_solve: ") + romface_result_string(failed));
    if (status) return py::make_tuple(out, bits);
    return py::object(std::move(out));
  }

  py::object solve_frame(const py::handle& markers_in, double time, bool cleaned, bool normalize) {
    const py::array_t<float> m = float_array(markers_in, "markers", 2, 3);
    py::array_t<float> frames({py::ssize_t(1), m.shape(0), py::ssize_t(3)});
    std::memcpy(frames.mutable_data(), m.data(), sizeof(float) * size_t(m.size()));
    py::array_t<double> times(1);
    times.mutable_data()[0] = time;
    py::array_t<float> out = solve(frames, times, cleaned, false, normalize);
    return out.reshape({py::ssize_t(bones()), py::ssize_t(10)});
  }

  py::array_t<uint32_t> bone_status() const {
    py::array_t<uint32_t> out{py::ssize_t(bones())};
    std::memcpy(out.mutable_data(), romface_solver_bone_status(s.get()),
                sizeof(uint32_t) * bones());
    return out;
  }

  py::dict frame_info() const {
    romface_frame_info info{};
    romface_solver_frame_info(s.get(), &info);
    py::dict d;
    d["missing_markers"] = info.missing_markers;
    d["held_markers"] = info.held_markers;
    d["outlier_markers"] = info.outlier_markers;
    d["swapped_markers"] = info.swapped_markers;
    d["clamped_bones"] = info.clamped_bones;
    d["constrained_bones"] = info.constrained_bones;
    d["stabilised"] = info.stabilised != 0;
    d["stabilise_rms"] = info.stabilise_rms;
    d["fit_rms"] = info.fit_rms;
    d["fit_iterations"] = info.fit_iterations;
    return d;
  }
};

void register_takes(py::module_& m) {
  py::class_<PyTake>(m, "Take", "A take: marker names, rate, times and positions.")
      .def_readonly("names", &PyTake::names, "Marker names, in the file's order.")
      .def_readonly("rate", &PyTake::rate, "Frames per second.")
      .def_readonly("units", &PyTake::units, "Length units as the file wrote them.")
      .def_readonly("times", &PyTake::times, "Seconds, one per frame (float64).")
      .def_readonly("positions", &PyTake::positions,
                    "frames x markers x 3 (float32), NaN where a marker is missing.")
      .def_readonly("cleaned", &PyTake::cleaned, "Made by romface.clean.")
      .def("positions_for", &PyTake::positions_for, py::arg("names"),
           "The positions of these markers in this order (e.g. rig.marker_names), NaN for a "
           "name the take lacks.");
  m.def("save_take", &save_take, py::arg("take"), py::arg("path"),
        "Writes the take in the format of the path's extension (.trc, .c3d, .take), atomically.");

  py::class_<PyProfile>(m, "Profile",
                        "A performance profile: romface profile's JSON, from a file or built in "
                        "memory by romface.profile_from_takes.")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_readonly("path", &PyProfile::path,
                    "Its file; \"\" for a profile built in memory until it is saved.")
      .def_property_readonly("marker_names", &PyProfile::marker_names)
      .def_property_readonly(
          "units",
          [](const PyProfile& p) { return std::string(romface_profile_units(p.runtime())); },
          "Capture units as the profile says: \"mm\", \"cm\" or \"m\" (a live stream's too).")
      .def_property_readonly(
          "rate", [](const PyProfile& p) { return romface_profile_rate_hz(p.runtime()); },
          "The capture rate it was built at (Hz), 0 if unknown.")
      .def("save", &PyProfile::save, py::arg("path"),
           "Writes the profile's JSON to path atomically (a profile from profile_from_takes: "
           "the bytes romface profile writes); path becomes the profile's path.");
  m.def("clean", &clean, py::arg("take"), py::arg("profile"),
        "The take cleaned as romface bake cleans it (the profile's cleaning block, stabilisation "
        "and jaw hierarchy); solve it with cleaned=True.");
  py::class_<PyMapping>(m, "Mapping", "A mapping JSON: which marker drives which bone.")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_readonly("path", &PyMapping::path);
}

void register_rig(py::module_& m) {
  py::class_<PyRig, std::shared_ptr<PyRig>>(m, "Rig", "A profile and mapping bound to a skeleton.")
      .def(py::init(&rig_from_skeleton), py::arg("profile"), py::arg("mapping"), py::arg("names"),
           py::arg("parents"), py::arg("rest"),
           "From a skeleton: bone names, parent indices (-1: a root) and rest local transforms "
           "(bones x 10 float32: translation xyz, rotation xyzw, scale xyz).")
      .def_static("from_model", &rig_from_model, py::arg("profile"), py::arg("mapping"),
                  py::arg("model"),
                  "From a skinned glTF model (.glb/.gltf): its skin is the skeleton, loaded as "
                  "romface bake loads it.")
      .def_property_readonly("bone_names", &PyRig::bone_names)
      .def_property_readonly("marker_names", &PyRig::marker_names,
                             "The order Solver.solve wants the markers in.")
      .def_property_readonly("parents", &PyRig::parents, "Each bone's parent index, -1 for a root.")
      .def_readonly("rest", &PyRig::rest,
                    "bones x 10 float32 (read-only): the skeleton's rest local transforms (the "
                    "model's, or those given).")
      .def_property_readonly(
          "driven", &PyRig::driven,
          "Per bone: whether the mapping drives it (romface_rig_bone_is_driven).");

  const std::pair<const char*, uint32_t> bits[] = {{"BONE_DRIVEN", ROMFACE_BONE_DRIVEN},
                                                   {"BONE_CLAMPED", ROMFACE_BONE_CLAMPED},
                                                   {"BONE_HELD", ROMFACE_BONE_HELD},
                                                   {"BONE_EASING", ROMFACE_BONE_EASING},
                                                   {"BONE_UNSTABILISED", ROMFACE_BONE_UNSTABILISED},
                                                   {"BONE_CONSTRAINED", ROMFACE_BONE_CONSTRAINED}};
  for (const auto& bit : bits) m.attr(bit.first) = bit.second;
}

void register_solver(py::module_& m) {
  py::class_<PySolver>(m, "Solver", "Per-character solver state (one per thread).")
      .def(py::init<std::shared_ptr<PyRig>, const std::string&, bool, bool>(), py::arg("rig"),
           py::arg("method") = "default", py::arg("smoothing") = false, py::arg("refine") = false)
      .def("solve", &PySolver::solve, py::arg("positions"), py::arg("times"),
           py::arg("cleaned") = false, py::arg("status") = false, py::arg("normalize") = false,
           "Solves every frame: positions (frames x rig markers x 3, float32), times (seconds). "
           "Returns frames x bones x 10 float32 (translation xyz, rotation xyzw, scale xyz: "
           "local, parent space); with status=True a tuple (poses, status), status frames x "
           "bones uint32 of BONE_* bits. normalize=True divides each rotation by its float "
           "length as romface bake does before writing its keys. The interpreter lock is "
           "released while it runs.")
      .def("solve_frame", &PySolver::solve_frame, py::arg("markers"), py::arg("time"),
           py::arg("cleaned") = false, py::arg("normalize") = false,
           "One live frame: markers (rig markers x 3) -> bones x 10.")
      .def_property_readonly("bone_status", &PySolver::bone_status,
                             "The last solved frame's BONE_* bits per bone (uint32).")
      .def_property_readonly("frame_info", &PySolver::frame_info,
                             "The last solved frame's summary (romface_frame_info) as a dict.");
}

}  // namespace
}  // namespace romface_python

PYBIND11_MODULE(romface, m) {
  namespace rp = romface_python;
  m.doc() = "romface: bone poses for a face from optical facial motion capture (docs/python.md)";
  rp::error_type() = pybind11::reinterpret_steal<pybind11::object>(
      PyErr_NewException("romface.Error", PyExc_Exception, nullptr));
  rp::error_type().attr("__doc__") =
      "A refusal from romface: .code (the runtime's romface_result, 0 for a take's reader), .path "
      "(the JSON path or file:line of the culprit) and .message (the whole message).";
  m.attr("Error") = rp::error_type();
  rp::register_takes(m);
  rp::register_reading(m);
  rp::register_profile_building(m);
  rp::register_rig(m);
  rp::register_solver(m);
  rp::register_natnet(m);
}
