// romface.NatNetClient (docs/python.md): live markers from OptiTrack Motive or `romface stream
// --natnet-server`, on the tools' client (io/natnet_client.h): no thread, non-blocking sockets.
// poll() reads what is pending and never blocks; next() and iteration wait on the sockets with
// the interpreter lock released. Every frame handed out is a LiveFrame owning a copy of its
// positions.
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "module.h"
#include "natnet_client.h"

namespace romface_python {
namespace {

namespace tools = romface::tools;
using Clock = tools::NatNetClient::Clock;

struct PyLiveFrame {
  int32_t frame_number = 0;
  double time = 0.0;             // the server's timestamp, seconds
  py::array_t<float> positions;  // markers x 3 in the client's units, NaN where missing
  uint32_t occluded = 0;         // missing markers in this frame
};

double metres_per_unit(const std::string& units) {
  if (units == "mm") return 0.001;
  if (units == "cm") return 0.01;
  if (units == "m") return 1.0;
  throw py::value_error("units=\"" + units + "\": expected \"mm\", \"cm\" or \"m\"");
}

class PyNatNetClient {
 public:
  PyNatNetClient(const std::string& server, const std::string& marker_set, const std::string& local,
                 const std::string& multicast, const std::string& units, double connect_timeout) {
    const double scale = metres_per_unit(units);
    if (!std::isfinite(connect_timeout) || connect_timeout <= 0.0 || connect_timeout > 86400.0)
      throw py::value_error("connect_timeout=" + std::string(py::str(py::float_(connect_timeout))) +
                            ": expected seconds above 0, at most 86400");
    tools::NatNetClientOptions options =
        tools::natnet_client_options(server, local, marker_set, multicast);
    options.connect_timeout_seconds = connect_timeout;
    std::string error;
    if (!client_.open(options, error)) {
      // The tools' text names the tool's flag; here it is the server argument.
      const std::string flag = "--natnet: ";
      if (error.compare(0, flag.size(), flag) == 0) error = "server " + error.substr(flag.size());
      raise_error(0, server, error);
    }
    client_.set_output_units_metres(scale);
    server_ = server;
  }

  // The state's identifier (natnet_state_name gives the HUD's words: "no answer", ...).
  std::string state() const {
    switch (client_.state()) {
      case tools::NatNetState::connecting:
        return "connecting";
      case tools::NatNetState::no_answer:
        return "no_answer";
      case tools::NatNetState::waiting_models:
        return "waiting_models";
      case tools::NatNetState::streaming:
        return "streaming";
      case tools::NatNetState::failed:
        return "failed";
    }
    return "failed";
  }
  std::string message() const { return client_.message(); }
  std::vector<std::string> marker_names() const {
    return client_.marker_order().empty() ? client_.stream_marker_names() : client_.marker_order();
  }
  double rate() const { return client_.frame_rate_hz(); }
  void set_marker_order(std::vector<std::string> names) {
    client_.set_marker_order(std::move(names));
  }

  // Reads what is pending; the newest frame accepted since the last one handed out, or None.
  py::object poll() {
    check_open();
    client_.poll(Clock::now());
    return take_new();
  }

  // Every frame accepted since the last call, in arrival order (a recorder's read: nothing is
  // skipped, as poll() skips all but the newest).
  py::list poll_all() {
    check_open();
    py::list frames;
    for (py::object frame = read_frame(); !frame.is_none(); frame = read_frame())
      frames.append(frame);
    return frames;
  }

  // Waits up to `timeout` seconds for the next frame (the lock released while waiting); the
  // frames come one by one, none skipped.
  py::object next(double timeout) {
    if (!(timeout >= 0.0) || !std::isfinite(timeout))
      throw py::value_error("timeout=" + std::string(py::str(py::float_(timeout))) +
                            ": expected seconds, 0 or more");
    const Clock::time_point deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                          std::chrono::duration<double>(timeout));
    check_open();
    for (;;) {
      py::object frame = read_frame();
      if (!frame.is_none()) return frame;
      const Clock::time_point now = Clock::now();
      if (now >= deadline) return py::none();
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
      {
        py::gil_scoped_release release;
        client_.wait(int(std::min<long long>(left.count() + 1, 50)));
      }
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C
    }
  }

  // Iteration: every new frame, waiting as long as it takes; romface.Error once failed.
  py::object iterate() {
    for (;;) {
      if (!client_.is_open()) throw py::stop_iteration();
      if (client_.state() == tools::NatNetState::failed)
        raise_error(0, client_.server_address(), client_.message());
      py::object frame = next(0.1);
      if (!frame.is_none()) return frame;
    }
  }

  py::dict counters() const {
    const tools::NatNetCounters& c = client_.counters();
    py::dict d;
    d["received"] = c.received;
    d["frames"] = c.frames;
    d["duplicates"] = c.duplicates;
    d["reordered"] = c.reordered;
    d["before_models"] = c.before_models;
    d["model_mismatch"] = c.model_mismatch;
    d["control"] = c.control;
    d["truncated"] = c.truncated;
    d["malformed"] = c.malformed;
    d["unknown"] = c.unknown;
    d["foreign"] = c.foreign;
    d["dropped"] = c.dropped;
    d["gap_events"] = c.gap_events;
    d["restarts"] = c.restarts;
    d["occluded"] = c.occluded;
    d["model_reads"] = c.model_reads;
    d["connects_sent"] = c.connects_sent;
    d["with_precision_timestamp"] = c.with_precision_timestamp;
    d["without_precision_timestamp"] = c.without_precision_timestamp;
    return d;
  }

  void close() { client_.close(); }

 private:
  void check_open() const {
    if (!client_.is_open())
      throw py::value_error("NatNetClient of " + server_ + ": the client is closed");
  }

  // Reads pending datagrams one at a time until one gives a new frame (returned), or none is
  // left (None).
  py::object read_frame() {
    constexpr int kMaxDatagrams = 4096;
    for (int i = 0; i < kMaxDatagrams; ++i) {
      const uint64_t before = client_.counters().received;
      client_.poll(Clock::now(), 1);
      py::object frame = take_new();
      if (!frame.is_none() || client_.counters().received == before) return frame;
    }
    return py::none();
  }

  py::object take_new() {
    if (!client_.has_frame()) return py::none();
    const tools::NatNetFrame& latest = client_.latest();
    if (handed_out_ && *handed_out_ == latest.sequence) return py::none();
    handed_out_ = latest.sequence;
    PyLiveFrame frame;
    frame.frame_number = latest.frame_number;
    frame.time = latest.timestamp;
    frame.occluded = latest.occluded;
    const py::ssize_t markers = py::ssize_t(latest.markers.size() / 3);
    frame.positions = py::array_t<float>({markers, py::ssize_t(3)});
    std::copy(latest.markers.begin(), latest.markers.end(), frame.positions.mutable_data());
    return py::cast(std::move(frame));
  }

  tools::NatNetClient client_;
  std::string server_;
  std::optional<uint64_t> handed_out_;  // sequence of the last frame handed out
};

}  // namespace

void register_natnet(py::module_& m) {
  py::class_<PyLiveFrame>(m, "LiveFrame", "One live frame of a NatNetClient.")
      .def_readonly("frame_number", &PyLiveFrame::frame_number, "The server's frame number.")
      .def_readonly("time", &PyLiveFrame::time, "The server's timestamp, seconds.")
      .def_readonly("positions", &PyLiveFrame::positions,
                    "markers x 3 float32 (NatNetClient.marker_names order, its units), NaN "
                    "where missing: a copy owned by the frame.")
      .def_readonly("occluded", &PyLiveFrame::occluded, "Missing markers in this frame.");

  py::class_<PyNatNetClient>(
      m, "NatNetClient",
      "A NatNet client (OptiTrack Motive, romface stream --natnet-server): no thread, "
      "non-blocking sockets. server is \"HOST\" or \"HOST:PORT\" (command port, default 1510); "
      "marker_set \"\" takes the only one; local: the interface's IPv4; multicast: the group "
      "(unicast when \"\"); units: the output units (\"mm\", \"cm\", \"m\"); connect_timeout: "
      "seconds without an answer before the state is \"no_answer\" (it keeps trying). Opening "
      "fails with romface.Error naming the address and the OS reason.")
      .def(py::init<const std::string&, const std::string&, const std::string&, const std::string&,
                    const std::string&, double>(),
           py::arg("server") = "127.0.0.1", py::arg("marker_set") = "", py::kw_only(),
           py::arg("local") = "", py::arg("multicast") = "", py::arg("units") = "mm",
           py::arg("connect_timeout") = 2.0)
      .def_property_readonly("state", &PyNatNetClient::state,
                             "\"connecting\", \"no_answer\", \"waiting_models\", \"streaming\" "
                             "or \"failed\".")
      .def_property_readonly("message", &PyNatNetClient::message,
                             "Why the state is not streaming (\"\" when none).")
      .def_property_readonly("marker_names", &PyNatNetClient::marker_names,
                             "The output order: set_marker_order's, else the bound marker "
                             "set's names ([] until bound).")
      .def_property_readonly("rate", &PyNatNetClient::rate,
                             "The nominal frame rate (Hz), 0 while unknown.")
      .def_property_readonly("counters", &PyNatNetClient::counters,
                             "The client's NatNetCounters as a dict.")
      .def("set_marker_order", &PyNatNetClient::set_marker_order, py::arg("names"),
           "Frames come out in this order (e.g. rig.marker_names), NaN for names the set lacks.")
      .def("poll", &PyNatNetClient::poll,
           "Never blocks: reads what is pending, returns the newest frame accepted since the "
           "last poll/next, or None.")
      .def("poll_all", &PyNatNetClient::poll_all,
           "Never blocks: every frame accepted since the last call, in arrival order (none "
           "skipped: for recording), possibly [].")
      .def("next", &PyNatNetClient::next, py::arg("timeout") = 1.0,
           "Waits up to timeout seconds (the interpreter lock released) for the next frame, "
           "none skipped; None if none came.")
      .def("__iter__", [](py::object self) { return self; })
      .def("__next__", &PyNatNetClient::iterate,
           "Blocks until the next frame (none skipped); raises romface.Error when the state "
           "becomes failed.")
      .def("close", &PyNatNetClient::close, "Closes the sockets.")
      .def("__enter__", [](py::object self) { return self; })
      .def("__exit__", [](PyNatNetClient& self, const py::args&) { self.close(); });
}

}  // namespace romface_python
