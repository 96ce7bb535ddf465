// The NatNet replay server (natnet_server.h): request handling and frame sending.
#include "natnet_server.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace romface::tools {
namespace {

constexpr uint64_t kClockFrequency = 10000000;  // suffix timestamps in 100 ns ticks, as Motive

double seconds(NatNetServer::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

bool NatNetServer::open(const NatNetServerOptions& options, std::string& error) {
  close();
  options_ = options;
  if (!natnet::layout_of(options.bitstream, layout_)) {
    error = "--bitstream: NatNet " + natnet::short_string(options.bitstream) +
            " is not one romface writes (" + natnet::supported_versions_text() + ")";
    return false;
  }
  if (!options.precision_timestamp && layout_ != natnet::Layout::v4_0) {
    error =
        "--no-precision-timestamp: only NatNet 4.0 frames come with or without the precision "
        "timestamp (3.x never has it, 4.1 always), not " +
        natnet::short_string(options.bitstream);
    return false;
  }
  uint32_t address = 0;
  if (!parse_ipv4(options.address, address)) {
    error = "\"" + options.address + "\" is not an IPv4 address of this machine";
    return false;
  }
  if (options.marker_names.empty()) {
    error = "the NatNet server needs at least one marker name";
    return false;
  }
  if (!options.multicast_group.empty() &&
      (!parse_ipv4(options.multicast_group, group_) || !is_multicast(group_))) {
    error = "--multicast: \"" + options.multicast_group +
            "\" is not a multicast group (224.0.0.0 "
            "to 239.255.255.255)";
    return false;
  }
  if (!command_.open(address, options.command_port, false, error)) {
    error = "NatNet command port: " + error;
    return false;
  }
  if (!data_.open(address, options.data_port, true, error) ||
      (group_ != 0 && !data_.set_multicast_sending(address, 1, true, error))) {
    error = "NatNet data port: " + error;
    close();
    return false;
  }
  in_.assign(65536 + 16, 0);
  build_models();
  return true;
}

void NatNetServer::close() {
  command_.close();
  data_.close();
  clients_.clear();
  ready_ = false;
  models_changed_ = false;
  group_ = 0;
  counters_ = NatNetServerCounters{};
}

void NatNetServer::build_models() {
  models_ = natnet::ModelDefinitions{};
  natnet::MarkerSetDescription set;
  set.name = options_.marker_set;
  set.markers = options_.marker_names;
  models_.marker_sets.push_back(set);
  if (layout_ == natnet::Layout::v4_1) {
    natnet::AssetDescription asset;
    asset.name = options_.marker_set;
    asset.type = 1;  // trained markerset
    asset.id = options_.asset_id;
    for (std::size_t i = 0; i < options_.marker_names.size(); ++i) {
      natnet::AssetMarkerDescription m;
      m.name = options_.marker_names[i];
      m.id = int32_t(i + 1);
      m.size = 0.003f;
      asset.markers.push_back(m);
    }
    models_.assets.push_back(asset);
  }
  set_xyz_.assign(options_.marker_names.size() * 3, 0.0f);
  last_known_.assign(options_.marker_names.size() * 3, 0.0f);
}

void NatNetServer::set_marker_names(std::vector<std::string> names) {
  options_.marker_names = std::move(names);
  build_models();
  models_changed_ = true;
}

void NatNetServer::touch_client(uint32_t ipv4, uint16_t port, Clock::time_point now) {
  for (Client& c : clients_)
    if (c.ipv4 == ipv4 && c.port == port) {
      c.last_heard = now;
      return;
    }
  clients_.push_back(Client{ipv4, port, now});
}

// Over 80 lines: one switch over the requests a client sends (connect, models, FrameRate and
// Bitstream requests, keep-alive, disconnect, others), each case a few lines.
std::size_t NatNetServer::poll(Clock::time_point now) {
  std::size_t handled = 0;
  std::string ignored;
  for (;;) {
    uint32_t from = 0;
    uint16_t port = 0;
    const long n = command_.receive(in_.data(), in_.size(), from, port);
    if (n < 0) break;
    ++handled;
    ++counters_.received;
    natnet::Header header;
    const uint8_t* payload = nullptr;
    if (std::size_t(n) > in_.size() || natnet::decode_header(in_.data(), std::size_t(n), header,
                                                             payload) != natnet::DecodeStatus::ok) {
      ++counters_.ignored;
      continue;
    }
    switch (header.message_id) {
      case natnet::kConnect: {
        ++counters_.connects;
        touch_client(from, port, now);
        natnet::ServerInfo info;
        info.application = options_.application;
        info.application_version = options_.application_version;
        info.natnet_version = options_.bitstream;
        info.has_connection_info = true;
        info.clock_frequency = kClockFrequency;
        info.data_port = data_.port();
        info.multicast = group_ != 0;
        info.multicast_group = group_;
        natnet::encode_server_info(info, out_);
        command_.send_to(from, port, out_.data(), out_.size(), ignored);
        break;
      }
      case natnet::kRequestModelDef:
        ++counters_.model_requests;
        touch_client(from, port, now);
        if (natnet::encode_model_definitions(models_, layout_, out_)) {
          command_.send_to(from, port, out_.data(), out_.size(), ignored);
          ready_ = true;
        }
        break;
      case natnet::kRequest: {
        ++counters_.requests;
        touch_client(from, port, now);
        const char* text = reinterpret_cast<const char*>(payload);
        const std::string command(text, strnlen(text, header.payload_size));
        if (command == "FrameRate" && options_.frame_rate > 0.0f) {
          natnet::encode_response_float(options_.frame_rate, out_);
        } else if (command == "Bitstream") {
          natnet::encode_response_string("Bitstream," + natnet::short_string(options_.bitstream),
                                         out_);
        } else {
          natnet::encode_empty(natnet::kUnrecognizedRequest, out_);
        }
        command_.send_to(from, port, out_.data(), out_.size(), ignored);
        break;
      }
      case natnet::kKeepAlive:
        ++counters_.keepalives;
        touch_client(from, port, now);
        break;
      case natnet::kDisconnect:
        clients_.erase(
            std::remove_if(clients_.begin(), clients_.end(),
                           [&](const Client& c) { return c.ipv4 == from && c.port == port; }),
            clients_.end());
        break;
      default:
        ++counters_.ignored;
        break;
    }
  }
  // Unicast clients that went quiet (no keep-alive) are dropped, as Motive does.
  clients_.erase(std::remove_if(clients_.begin(), clients_.end(),
                                [&](const Client& c) {
                                  return seconds(now - c.last_heard) >
                                         options_.client_timeout_seconds;
                                }),
                 clients_.end());
  return handled;
}

bool NatNetServer::send_frame(int32_t frame_number, double timestamp, const float* xyz_metres,
                              std::string& error, const natnet::FrameContent* extra) {
  const std::size_t markers = options_.marker_names.size();
  if (extra) {
    frame_ = *extra;
  } else {
    frame_ = natnet::FrameContent{};
  }
  // The marker set: (0,0,0) for a missing marker, as Motive.
  std::vector<float>& set_xyz = set_xyz_;
  for (std::size_t i = 0; i < markers * 3; i += 3) {
    const bool present = std::isfinite(xyz_metres[i]) && std::isfinite(xyz_metres[i + 1]) &&
                         std::isfinite(xyz_metres[i + 2]);
    for (int k = 0; k < 3; ++k) {
      set_xyz[i + k] = present ? xyz_metres[i + k] : 0.0f;
      if (present) last_known_[i + k] = xyz_metres[i + k];
    }
  }
  frame_.frame_number = frame_number;
  frame_.marker_sets.insert(frame_.marker_sets.begin(),
                            natnet::MarkerSetData{options_.marker_set, set_xyz.data(), markers});
  if (layout_ == natnet::Layout::v4_1) {
    natnet::AssetData asset;
    asset.id = options_.asset_id;
    for (std::size_t i = 0; i < markers; ++i) {
      const bool present =
          set_xyz[i * 3] != 0.0f || set_xyz[i * 3 + 1] != 0.0f || set_xyz[i * 3 + 2] != 0.0f;
      natnet::AssetMarkerData m;
      m.id = int32_t(i + 1);
      std::memcpy(m.position, &last_known_[i * 3], 12);
      m.size = 0.003f;
      m.params = present ? int16_t(natnet::kMarkerModelSolved | natnet::kMarkerHasModel)
                         : int16_t(natnet::kMarkerOccluded | natnet::kMarkerHasModel);
      asset.markers.push_back(m);
      if (options_.labeled == LabeledOcclusion::none ||
          (!present && options_.labeled == LabeledOcclusion::left_out))
        continue;
      natnet::LabeledMarker labeled;
      labeled.id = int32_t((uint32_t(options_.asset_id) << 16) | uint32_t(i + 1));
      std::memcpy(labeled.position, &last_known_[i * 3], 12);
      labeled.size = 0.003f;
      labeled.params = m.params;
      labeled.residual = present ? 0.0002f : 0.0f;
      frame_.labeled.push_back(labeled);
    }
    frame_.assets.insert(frame_.assets.begin(), asset);
  }
  frame_.timestamp = timestamp;
  // The integer stamps from the time within [0, 2^32) s (a take's times may be anything finite):
  // every conversion below is then in range.
  const double t = timestamp > 0.0 ? std::min(timestamp, 4294967295.0) : 0.0;  // NaN: 0
  const uint64_t ticks = uint64_t(t * double(kClockFrequency));
  frame_.stamp_mid_exposure = ticks;
  frame_.stamp_data_received = ticks + 20000;  // 2 ms later
  frame_.stamp_transmit = ticks + 30000;
  frame_.precision_seconds = uint32_t(t);
  frame_.precision_fraction = uint32_t((t - std::floor(t)) * 4294967295.0);
  frame_.precision_timestamp = options_.precision_timestamp;
  if (models_changed_) frame_.params = int16_t(frame_.params | natnet::kFrameModelsChanged);
  models_changed_ = false;
  if (!natnet::encode_frame(frame_, layout_, out_)) {
    error = "a NatNet frame of " + std::to_string(markers) + " markers does not fit a datagram";
    return false;
  }
  ++counters_.frames_sent;
  return send_raw(out_, error);
}

bool NatNetServer::send_raw(const std::vector<uint8_t>& datagram, std::string& error) {
  if (group_ != 0)
    return data_.send_to(group_, data_.port(), datagram.data(), datagram.size(), error);
  for (const Client& c : clients_)
    if (!data_.send_to(c.ipv4, c.port, datagram.data(), datagram.size(), error)) return false;
  return true;
}

}  // namespace romface::tools
