// What the romface Python module's files share (docs/python.md): romface.Error, the array checks,
// the take and profile objects, and each file's registration. romface_module.cpp holds takes,
// mappings, rigs and solvers; module_profile.cpp the reading and cleaning keywords,
// profile_from_takes and Profile.save; module_natnet.cpp the NatNet client.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <string>
#include <vector>

#include "profile_cleaning.h"
#include "romface/romface.h"
#include "take_io.h"

namespace romface_python {

namespace py = pybind11;

// romface.Error: .code (the runtime's romface_result, or 0 for the tools' errors), .path (the JSON
// path, or file:line), .message.
py::object& error_type();
[[noreturn]] void raise_error(int code, const std::string& path, const std::string& message);
[[noreturn]] void raise_runtime(const romface_error& err);
// A Python warning (UserWarning) with this text; throws when the warning filter makes it an error.
void warn(const std::string& message);

// A C-contiguous float32 array of `ndim` dimensions, refused by name otherwise: TypeError for
// another dtype, ValueError for another shape (`last` > 0: the last dimension's size).
py::array_t<float> float_array(const py::handle& value, const char* name, py::ssize_t ndim,
                               py::ssize_t last);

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
  py::array_t<float> positions_for(const std::vector<std::string>& wanted) const;
};

// The Python view of a tools' take: float32 positions (NaN where missing), float64 times.
PyTake take_view(std::shared_ptr<const romface::tools::Take> source, const std::string& path,
                 bool cleaned);

// A performance profile: read from a file, or built in memory by profile_from_takes.
struct PyProfile {
  std::string path;   // its file; "" for one built in memory until it is saved
  std::string label;  // what errors name: the path, or "the profile of TAKE, ..."
  std::string text;   // the JSON's bytes: the file's, or as `romface profile` writes them
  std::shared_ptr<const romface::pipeline::LoadedProfile> loaded;  // runtime object and JSON

  explicit PyProfile(const std::string& file);  // romface.Error naming the file
  // An in-memory profile from the JSON text `romface profile` would write; `label` names it.
  PyProfile(std::string json_text, std::string label);
  const romface_profile* runtime() const { return loaded->runtime.get(); }
  // A LoadedProfile of its own (the runtime object parsed again from `text`), for a bake rig.
  romface::pipeline::LoadedProfile copy() const;
  std::vector<std::string> marker_names() const;
  // Writes `text` to `file` atomically; the profile's path becomes `file`.
  void save(const std::string& file);
};

// Registration of each file's part of the module.
void register_profile_building(py::module_& m);
void register_natnet(py::module_& m);
void register_reading(py::module_& m);

}  // namespace romface_python
