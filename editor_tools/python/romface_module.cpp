// The romface Python module (docs/python.md): the C API and the tools' pipeline with NumPy
// arrays. Nothing is solved or read twice: a take is read by the tools' readers, a rig and its
// solver are the runtime's, and Solver.solve writes the runtime's transforms straight into the
// array it returns (romface_transform is 10 floats: translation xyz, rotation xyzw, scale xyz).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "bake.h"
#include "errors.h"
#include "profile_cleaning.h"
#include "romface/romface.h"
#include "take_io.h"

namespace py = pybind11;

namespace {

static_assert(sizeof(romface_transform) == 10 * sizeof(float), "10 floats per bone");

// romface.Error: .code (the runtime's romface_result, or 0 for the tools' errors), .path (the JSON
// path, or file:line), .message.
py::object& error_type() {
  static py::object type;
  return type;
}

[[noreturn]] void raise_error(int code, const std::string& path, const std::string& message) {
  py::object error = error_type()(message);
  error.attr("code") = code;
  error.attr("path") = path;
  error.attr("message") = message;
  PyErr_SetObject(error_type().ptr(), error.ptr());
  throw py::error_already_set();
}

[[noreturn]] void raise_runtime(const romface_error& err) {
  raise_error(int(err.code), err.path, err.message);
}

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// A C-contiguous float32 array of `ndim` dimensions, refused by name otherwise: TypeError for
// another dtype, ValueError for another shape (`last` > 0: the last dimension's size).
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

struct PyTake {
  std::shared_ptr<const romface::tools::Take> source;  // as read (doubles), for clean and save
  std::string path;
  bool cleaned = false;
  std::vector<std::string> names;
  double rate = 0.0;
  std::string units;
  py::array_t<double> times;
  py::array_t<float> positions;  // frames x markers x 3, NaN where missing

  // The positions of `wanted` markers in that order: NaN for a name the take lacks.
  py::array_t<float> positions_for(const std::vector<std::string>& wanted) const {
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
};

// The Python view of a tools' take: float32 positions (NaN where missing), float64 times.
PyTake take_view(std::shared_ptr<const romface::tools::Take> source, const std::string& path,
                 bool cleaned) {
  const romface::tools::Take& take = *source;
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

PyTake load_take(const std::string& path) {
  auto take = std::make_shared<romface::tools::Take>();
  romface::tools::TakeError error;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = romface::tools::load_take(path, *take, error);
  }
  if (!ok) raise_error(0, error.file, error.to_string());
  return take_view(std::move(take), path, false);
}

// Writes the take as read (or as cleaned) by the path's extension (.trc, .c3d, .take),
// atomically.
void save_take(const PyTake& take, const std::string& path) {
  romface::tools::TakeError error;
  romface::tools::TakeWriteOptions options;
  options.cleaned = take.cleaned;
  bool ok = false;
  {
    py::gil_scoped_release release;
    ok = romface::tools::save_take(path, *take.source, error, options);
  }
  if (!ok) raise_error(0, path, error.to_string());
}

// ---- profile, mapping, rig, solver

// A profile or mapping from its file (romface_*_load_file), or romface.Error.
template <class T, class Load>
T* load_file(Load load, const std::string& file) {
  romface_error err{};
  T* out = nullptr;
  if (load(file.c_str(), nullptr, &out, &err) != ROMFACE_OK) raise_runtime(err);
  return out;
}

struct PyProfile {
  std::string path;
  std::unique_ptr<romface_profile, decltype(&romface_profile_destroy)> p{nullptr,
                                                                         romface_profile_destroy};
  explicit PyProfile(const std::string& file) : path(file) {
    p.reset(load_file<romface_profile>(romface_profile_load_file, file));
  }
  std::vector<std::string> marker_names() const {
    std::vector<std::string> names;
    for (size_t i = 0; i < romface_profile_marker_count(p.get()); ++i)
      names.emplace_back(romface_profile_marker_name(p.get(), i));
    return names;
  }
};

// The take cleaned exactly as `romface bake` cleans it before solving: the profile's "cleaning"
// block, its stabilisation and jaw hierarchy (solve it with cleaned=True).
PyTake clean(const PyTake& take, const PyProfile& profile) {
  auto cleaned = std::make_shared<romface::tools::Take>(*take.source);
  try {
    const romface::pipeline::LoadedProfile loaded = romface::pipeline::load_profile(profile.path);
    py::gil_scoped_release release;
    romface::pipeline::clean_take_like_profile(*cleaned, take.path, loaded);
  } catch (const romface::pipeline::DataError& e) {
    raise_error(0, profile.path, e.message);
  }
  return take_view(std::move(cleaned), take.path, true);
}

struct PyMapping {
  std::string path;
  std::unique_ptr<romface_mapping, decltype(&romface_mapping_destroy)> m{nullptr,
                                                                         romface_mapping_destroy};
  explicit PyMapping(const std::string& file) : path(file) {
    m.reset(load_file<romface_mapping>(romface_mapping_load_file, file));
  }
};

// A rig made from a model (the bake's own loading: its skin is the skeleton) or from a skeleton
// given as arrays; it keeps what it was made from alive.
struct PyRig {
  std::shared_ptr<romface::pipeline::BakeRig> baked;  // from a model
  std::unique_ptr<romface_rig, decltype(&romface_rig_destroy)> own{nullptr, romface_rig_destroy};
  py::object profile, mapping;
  const romface_rig* rig() const { return baked ? baked->rig.get() : own.get(); }

  std::vector<std::string> bone_names() const {
    std::vector<std::string> names;
    for (size_t b = 0; b < romface_rig_bone_count(rig()); ++b)
      names.emplace_back(romface_rig_bone_name(rig(), b));
    return names;
  }
  std::vector<std::string> marker_names() const {
    std::vector<std::string> names;
    for (size_t m = 0; m < romface_rig_marker_count(rig()); ++m)
      names.emplace_back(romface_rig_marker_name(rig(), m));
    return names;
  }
};

std::shared_ptr<PyRig> rig_from_model(py::object profile, py::object mapping,
                                      const std::string& model) {
  auto rig = std::make_shared<PyRig>();
  romface::pipeline::BakeSettings settings;
  settings.profile_path = profile.cast<const PyProfile&>().path;
  settings.mapping_path = mapping.cast<const PyMapping&>().path;
  settings.model_path = model;
  try {
    rig->baked =
        std::make_shared<romface::pipeline::BakeRig>(romface::pipeline::load_bake_rig(settings));
  } catch (const romface::pipeline::DataError& e) {
    raise_error(0, model, e.message);
  }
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
  const romface_skeleton_desc skeleton{
      names.size(), name_ptrs.data(), parents.data(),
      reinterpret_cast<const romface_transform*>(rest_array.data())};
  auto rig = std::make_shared<PyRig>();
  romface_error err{};
  romface_rig* r = nullptr;
  if (romface_rig_create(profile.cast<const PyProfile&>().p.get(),
                         mapping.cast<const PyMapping&>().m.get(), &skeleton, nullptr, &r,
                         &err) != ROMFACE_OK)
    raise_runtime(err);
  rig->own.reset(r);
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
  // bones x 10, written by the runtime in place; the interpreter lock released meanwhile.
  py::array_t<float> solve(const py::handle& positions_in, const py::handle& times_in,
                           bool cleaned) {
    const py::array_t<float> positions = float_array(positions_in, "positions", 3, 3);
    const auto times =
        py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(times_in);
    if (!times || times.ndim() != 1) throw py::value_error("times must be one-dimensional");
    const size_t frames = size_t(positions.shape(0));
    if (size_t(positions.shape(1)) != markers())
      throw py::value_error("positions must have the rig's " + std::to_string(markers()) +
                            " markers (rig.marker_names) as its second dimension, not " +
                            std::to_string(positions.shape(1)));
    if (size_t(times.shape(0)) != frames)
      throw py::value_error("times must have one entry per frame (" + std::to_string(frames) +
                            "), not " + std::to_string(times.shape(0)));
    py::array_t<float> out({py::ssize_t(frames), py::ssize_t(bones()), py::ssize_t(10)});
    romface_transform* poses = reinterpret_cast<romface_transform*>(out.mutable_data());
    const float* p = positions.data();
    const double* t = times.data();
    romface_result failed = ROMFACE_OK;
    size_t at = 0;
    {
      py::gil_scoped_release release;
      const uint32_t flags = cleaned ? ROMFACE_FRAME_CLEANED : ROMFACE_FRAME_RAW;
      for (; at < frames && failed == ROMFACE_OK; ++at) {
        const romface_frame frame{p + at * markers() * 3, markers(), t[at], flags};
        failed = romface_solve(s.get(), &frame, poses + at * bones(), bones());
      }
    }
    if (failed != ROMFACE_OK)
      raise_error(int(failed), "frame " + std::to_string(at - 1),
                  std::string("romface_solve: ") + romface_result_string(failed));
    return out;
  }

  py::array_t<float> solve_frame(const py::handle& markers_in, double time, bool cleaned) {
    const py::array_t<float> m = float_array(markers_in, "markers", 2, 3);
    py::array_t<float> frames({py::ssize_t(1), m.shape(0), py::ssize_t(3)});
    std::memcpy(frames.mutable_data(), m.data(), sizeof(float) * size_t(m.size()));
    py::array_t<double> times(1);
    times.mutable_data()[0] = time;
    py::array_t<float> out = solve(frames, times, cleaned);
    return out.reshape({py::ssize_t(bones()), py::ssize_t(10)});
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

}  // namespace

PYBIND11_MODULE(romface, m) {
  m.doc() = "romface: bone poses for a face from optical facial motion capture (docs/python.md)";
  error_type() = py::reinterpret_steal<py::object>(
      PyErr_NewException("romface.Error", PyExc_Exception, nullptr));
  error_type().attr("__doc__") =
      "A refusal from romface: .code (the runtime's romface_result, 0 for a take's reader), .path "
      "(the JSON path or file:line of the culprit) and .message (the whole message).";
  m.attr("Error") = error_type();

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
  m.def("load_take", &load_take, py::arg("path"),
        "Reads a TRC, C3D or .take file (its format from its bytes). Raises romface.Error naming "
        "the file, line and culprit.");
  m.def("save_take", &save_take, py::arg("take"), py::arg("path"),
        "Writes the take in the format of the path's extension (.trc, .c3d, .take), atomically.");

  py::class_<PyProfile>(m, "Profile", "A performance profile (romface profile's JSON).")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_readonly("path", &PyProfile::path)
      .def_property_readonly("marker_names", &PyProfile::marker_names);
  m.def("clean", &clean, py::arg("take"), py::arg("profile"),
        "The take cleaned as romface bake cleans it (the profile's cleaning block, stabilisation "
        "and jaw hierarchy); solve it with cleaned=True.");
  py::class_<PyMapping>(m, "Mapping", "A mapping JSON: which marker drives which bone.")
      .def(py::init<const std::string&>(), py::arg("path"))
      .def_readonly("path", &PyMapping::path);

  py::class_<PyRig, std::shared_ptr<PyRig>>(m, "Rig", "A profile and mapping bound to a skeleton.")
      .def(py::init(&rig_from_skeleton), py::arg("profile"), py::arg("mapping"), py::arg("names"),
           py::arg("parents"), py::arg("rest"),
           "From a skeleton: bone names, parent indices (-1: a root) and rest local transforms "
           "(bones x 10 float32: translation xyz, rotation xyzw, scale xyz).")
      .def_static("from_model", &rig_from_model, py::arg("profile"), py::arg("mapping"),
                  py::arg("model"),
                  "From a skinned glTF model (.glb/.gltf): its skin is the skeleton.")
      .def_property_readonly("bone_names", &PyRig::bone_names)
      .def_property_readonly("marker_names", &PyRig::marker_names);

  py::class_<PySolver>(m, "Solver", "Per-character solver state (one per thread).")
      .def(py::init<std::shared_ptr<PyRig>, const std::string&, bool, bool>(), py::arg("rig"),
           py::arg("method") = "default", py::arg("smoothing") = false, py::arg("refine") = false)
      .def("solve", &PySolver::solve, py::arg("positions"), py::arg("times"),
           py::arg("cleaned") = false,
           "Solves every frame: positions (frames x rig markers x 3, float32), times (seconds). "
           "Returns frames x bones x 10 float32 (translation xyz, rotation xyzw, scale xyz: "
           "local, parent space). The interpreter lock is released while it runs.")
      .def("solve_frame", &PySolver::solve_frame, py::arg("markers"), py::arg("time"),
           py::arg("cleaned") = false, "One live frame: markers (rig markers x 3) -> bones x 10.")
      .def_property_readonly("frame_info", &PySolver::frame_info,
                             "The last solved frame's summary (romface_frame_info) as a dict.");
}
