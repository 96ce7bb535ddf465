// NatNet client: connection state machine, model binding and frame bookkeeping
// (natnet_client.h; the protocol in docs/natnet.md).
#include "natnet_client.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <limits>

namespace romface::tools {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr std::size_t kReceiveBufferSize = 65536 + 16;  // > any NatNet datagram

double seconds(NatNetClient::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

bool ieq(const std::string& a, const char* b) {
  std::size_t i = 0;
  for (; i < a.size() && b[i]; ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) !=
        std::tolower(static_cast<unsigned char>(b[i])))
      return false;
  return i == a.size() && !b[i];
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out;
}

}  // namespace

NatNetClientOptions natnet_client_options(const std::string& server, const std::string& local,
                                          const std::string& marker_set,
                                          const std::string& multicast_group) {
  NatNetClientOptions options;
  options.server = server;
  options.local = local;
  options.marker_set = marker_set;
  if (!multicast_group.empty()) {
    options.multicast = true;
    options.multicast_group = multicast_group;
  }
  return options;
}

const char* natnet_state_name(NatNetState state) {
  switch (state) {
    case NatNetState::connecting:
      return "connecting";
    case NatNetState::no_answer:
      return "no answer";
    case NatNetState::waiting_models:
      return "waiting for models";
    case NatNetState::streaming:
      return "streaming";
    case NatNetState::failed:
      return "failed";
  }
  return "?";
}

void NatNetClient::set_server_for_testing(const NatNetClientOptions& options) {
  close();
  options_ = options;
  std::string error;
  if (!parse_host_port(options.server, natnet::kDefaultCommandPort, server_ipv4_, server_port_,
                       error))
    server_ipv4_ = 0;
  buffer_.assign(kReceiveBufferSize, 0);
  set_state(NatNetState::connecting, "");
}

bool NatNetClient::open(const NatNetClientOptions& options, std::string& error,
                        Clock::time_point now) {
  close();
  options_ = options;
  if (!parse_host_port(options.server, natnet::kDefaultCommandPort, server_ipv4_, server_port_,
                       error)) {
    error = "--natnet: " + error;
    return false;
  }
  uint32_t local = is_loopback(server_ipv4_) ? 0x7F000001u : 0u;
  if (!options.local.empty() && !parse_ipv4(options.local, local)) {
    error = "--local: \"" + options.local + "\" is not an IPv4 address of this machine";
    return false;
  }
  if (!command_.open(local, 0, false, error)) {
    error = "NatNet command socket: " + error;
    return false;
  }
  if (options.multicast) {
    uint32_t group = 0;
    if (!parse_ipv4(options.multicast_group, group) || !is_multicast(group)) {
      error = "--multicast: \"" + options.multicast_group +
              "\" is not a multicast group (224.0.0.0 to 239.255.255.255; Motive's default is " +
              natnet::kDefaultMulticastGroup + ")";
      close();
      return false;
    }
    // Bound to any address so the group's datagrams (addressed to the group) arrive.
    if (!data_.open(0, options.data_port, true, error) ||
        !data_.join_multicast(group, local, error)) {
      error = "NatNet data socket (multicast " + options.multicast_group + ":" +
              std::to_string(options.data_port) + "): " + error;
      close();
      return false;
    }
  }
  buffer_.assign(kReceiveBufferSize, 0);
  opened_ = now;
  set_state(NatNetState::connecting, "connecting to the NatNet server at " + server_address());
  natnet::encode_connect(options_.client_version, out_);
  send_message(out_);
  ++counters_.connects_sent;
  last_connect_ = now;
  return true;
}

void NatNetClient::close() {
  command_.close();
  data_.close();
  state_ = NatNetState::connecting;
  message_.clear();
  has_server_info_ = false;
  server_info_ = natnet::ServerInfo{};
  has_models_ = false;
  models_ = natnet::ModelDefinitions{};
  reported_rate_ = 0.0f;
  models_wanted_ = false;
  set_name_.clear();
  set_markers_.clear();
  model_id_ = -1;
  labeled_index_.clear();
  labeled_seen_.clear();
  remap_.clear();
  matched_ = 0;
  has_frame_ = false;
  latest_ = NatNetFrame{};
  latest_.markers.assign(order_.size() * 3, kNaN);
  missing_.assign(order_.size() * 3, kNaN);
  measured_period_ = 0.0;
  counters_ = NatNetCounters{};
}

std::string NatNetClient::server_address() const {
  return ipv4_to_string(server_ipv4_) + ":" + std::to_string(server_port_);
}

std::string NatNetClient::server_description() const {
  if (!has_server_info_) return std::string();
  return server_info_.application + " " + natnet::to_string(server_info_.application_version) +
         ", NatNet " + natnet::short_string(server_info_.natnet_version);
}

double NatNetClient::frame_rate_hz() const {
  if (reported_rate_ > 0.0f) return reported_rate_;
  return measured_period_ > 0.0 ? 1.0 / measured_period_ : 0.0;
}

void NatNetClient::set_state(NatNetState state, std::string message) {
  state_ = state;
  message_ = std::move(message);
}

void NatNetClient::send_message(const std::vector<uint8_t>& packet) {
  if (!command_.is_open()) return;
  std::string ignored;  // a lost request is retried; nothing to report per datagram
  (void)command_.send_to(server_ipv4_, server_port_, packet.data(), packet.size(), ignored);
}

void NatNetClient::request_models(Clock::time_point now) {
  natnet::encode_empty(natnet::kRequestModelDef, out_);
  send_message(out_);
  last_model_request_ = now;
  models_wanted_ = true;
}

void NatNetClient::wait(int timeout_ms) const {
  if (data_.is_open() && timeout_ms > 0) {
    // Two sockets: split the wait (both are drained by poll() anyway).
    if (command_.wait_readable(timeout_ms / 2)) return;
    data_.wait_readable(timeout_ms - timeout_ms / 2);
    return;
  }
  command_.wait_readable(timeout_ms);
}

std::size_t NatNetClient::poll(Clock::time_point now, std::size_t max_datagrams) {
  const uint64_t before = counters_.frames;
  std::size_t read = 0;
  for (UdpSocket* socket : {&command_, &data_}) {
    while (socket->is_open() && read < max_datagrams) {
      uint32_t from = 0;
      uint16_t port = 0;
      const long n = socket->receive(buffer_.data(), buffer_.size(), from, port);
      if (n < 0) break;
      ++read;
      if (std::size_t(n) > buffer_.size()) {  // cut by the OS: cannot be NatNet (16-bit sizes)
        ++counters_.received;
        ++counters_.malformed;
        continue;
      }
      handle(buffer_.data(), std::size_t(n), from, now);
    }
  }
  if (!command_.is_open()) return std::size_t(counters_.frames - before);

  // Due messages.
  if (!has_server_info_) {
    if (seconds(now - last_connect_) >= options_.retry_seconds) {
      natnet::encode_connect(options_.client_version, out_);
      send_message(out_);
      ++counters_.connects_sent;
      last_connect_ = now;
    }
    if (state_ == NatNetState::connecting &&
        seconds(now - opened_) >= options_.connect_timeout_seconds) {
      char text[64];
      std::snprintf(text, sizeof text, "%g s", options_.connect_timeout_seconds);
      set_state(NatNetState::no_answer,
                "no NatNet server answered at " + server_address() + " within " + text +
                    " (still trying): is Motive running with streaming on (Settings > Streaming), "
                    "and is this its address and command port?");
    }
  } else {
    if (models_wanted_ && seconds(now - last_model_request_) >= options_.retry_seconds)
      request_models(now);
    if (!options_.multicast && seconds(now - last_keepalive_) >= options_.keepalive_seconds) {
      natnet::encode_empty(natnet::kKeepAlive, out_);
      send_message(out_);
      last_keepalive_ = now;
    }
  }
  return std::size_t(counters_.frames - before);
}

void NatNetClient::process_datagram(const void* data, std::size_t size, uint32_t from_ipv4,
                                    Clock::time_point now) {
  if (buffer_.empty()) buffer_.assign(kReceiveBufferSize, 0);
  handle(static_cast<const uint8_t*>(data), size, from_ipv4, now);
}

void NatNetClient::handle(const uint8_t* data, std::size_t size, uint32_t from_ipv4,
                          Clock::time_point now) {
  ++counters_.received;
  if (from_ipv4 != server_ipv4_) {
    ++counters_.foreign;
    return;
  }
  natnet::Header header;
  const uint8_t* payload = nullptr;
  const natnet::DecodeStatus status = natnet::decode_header(data, size, header, payload);
  if (status != natnet::DecodeStatus::ok) {
    ++(status == natnet::DecodeStatus::truncated ? counters_.truncated : counters_.malformed);
    return;
  }
  switch (header.message_id) {
    case natnet::kServerInfo:
      on_server_info(payload, header.payload_size, now);
      return;
    case natnet::kModelDef:
      on_model_definitions(payload, header.payload_size);
      return;
    case natnet::kFrameOfData:
      on_frame(payload, header.payload_size, now);
      return;
    case natnet::kResponse:
      ++counters_.control;
      if (header.payload_size == 4) {  // the answer to "FrameRate"
        float rate = 0.0f;
        std::memcpy(&rate, payload, 4);
        if (std::isfinite(rate) && rate > 0.0f && rate <= 100000.0f) reported_rate_ = rate;
      }
      return;
    case natnet::kConnect:
    case natnet::kRequest:
    case natnet::kRequestModelDef:
    case natnet::kRequestFrameOfData:
    case natnet::kMessageString:
    case natnet::kDisconnect:
    case natnet::kKeepAlive:
    case natnet::kUnrecognizedRequest:
      ++counters_.control;
      return;
    default:
      ++counters_.unknown;
      return;
  }
}

void NatNetClient::on_server_info(const uint8_t* payload, std::size_t size, Clock::time_point now) {
  natnet::ServerInfo info;
  const natnet::DecodeStatus status = natnet::decode_server_info(payload, size, info);
  if (status != natnet::DecodeStatus::ok) {
    ++(status == natnet::DecodeStatus::truncated ? counters_.truncated : counters_.malformed);
    return;
  }
  ++counters_.control;
  natnet::Layout layout;
  if (!natnet::layout_of(info.natnet_version, layout)) {
    server_info_ = info;
    has_server_info_ = true;
    set_state(NatNetState::failed,
              "the server (" + info.application + " " +
                  natnet::to_string(info.application_version) + ") streams NatNet " +
                  natnet::short_string(info.natnet_version) + "; romface reads NatNet " +
                  natnet::supported_versions_text() +
                  ": choose one of those as Motive's bitstream version (Settings > Streaming)");
    return;
  }
  const bool changed = !has_server_info_ || !(info.natnet_version == server_info_.natnet_version);
  server_info_ = std::move(info);
  has_server_info_ = true;
  layout_ = layout;
  if (changed || !has_models_) {
    has_models_ = false;
    set_state(NatNetState::waiting_models,
              "waiting for the model definitions of " + server_address());
    // The rate first: a server answers in order, so it is known when the models bind.
    natnet::encode_string_message(natnet::kRequest, "FrameRate", out_);
    send_message(out_);
    request_models(now);
  }
  last_keepalive_ = now;
}

void NatNetClient::on_model_definitions(const uint8_t* payload, std::size_t size) {
  if (!has_server_info_) {
    ++counters_.before_models;  // cannot be read without the server's version
    return;
  }
  natnet::ModelDefinitions models;
  const natnet::DecodeStatus status =
      natnet::decode_model_definitions(payload, size, layout_, models);
  if (status != natnet::DecodeStatus::ok) {
    ++(status == natnet::DecodeStatus::truncated ? counters_.truncated : counters_.malformed);
    return;
  }
  ++counters_.control;
  ++counters_.model_reads;
  models_ = std::move(models);
  has_models_ = true;
  models_wanted_ = false;
  bind_marker_set();
}

void NatNetClient::bind_marker_set() {
  const std::vector<natnet::MarkerSetDescription>& sets = models_.marker_sets;
  const natnet::MarkerSetDescription* chosen = nullptr;
  std::vector<std::string> names;
  for (const natnet::MarkerSetDescription& set : sets) names.push_back(set.name);
  if (!options_.marker_set.empty()) {
    chosen = models_.find_marker_set(options_.marker_set);
    if (!chosen) {
      set_state(NatNetState::failed, "the server has no marker set \"" + options_.marker_set +
                                         "\"" +
                                         (names.empty() ? std::string(" (it streams none)")
                                                        : " (it has: " + join(names) + ")"));
      return;
    }
  } else {
    std::vector<const natnet::MarkerSetDescription*> candidates;
    for (const natnet::MarkerSetDescription& set : sets)
      if (!ieq(set.name, "all")) candidates.push_back(&set);
    if (candidates.empty() && !sets.empty()) candidates.push_back(&sets.front());  // only "all"
    if (candidates.size() != 1) {
      set_state(NatNetState::failed,
                candidates.empty()
                    ? "the server streams no marker set: create one in Motive (a marker set asset "
                      "with the face's markers) and enable it for streaming"
                    : "the server streams " + std::to_string(candidates.size()) + " marker sets (" +
                          join(names) + "): choose one with --marker-set NAME");
      return;
    }
    chosen = candidates.front();
  }
  set_name_ = chosen->name;
  set_markers_ = chosen->markers;
  model_id_ = models_.model_id(set_name_);
  labeled_index_.clear();
  if (model_id_ >= 0) {
    // Asset markers carry ids; rigid bodies and skeletons number their markers from 1.
    const natnet::AssetDescription* asset = nullptr;
    for (const natnet::AssetDescription& a : models_.assets)
      if (a.name == set_name_) asset = &a;
    for (uint32_t i = 0; i < set_markers_.size(); ++i) {
      uint32_t id = i + 1;
      if (asset)
        for (const natnet::AssetMarkerDescription& m : asset->markers)
          if (m.name == set_markers_[i]) id = uint32_t(m.id) & 0xFFFFu;
      if (id >= labeled_index_.size()) labeled_index_.resize(id + 1, -1);
      labeled_index_[id] = int32_t(i);
    }
  }
  labeled_seen_.assign(set_markers_.size(), 0);
  rebuild_remap();
  set_state(NatNetState::streaming, "");
}

void NatNetClient::set_marker_order(std::vector<std::string> names) {
  order_ = std::move(names);
  rebuild_remap();
}

void NatNetClient::set_output_units_metres(double metres_per_unit) {
  scale_ = metres_per_unit > 0.0 ? float(1.0 / metres_per_unit) : 1.0f;
}

void NatNetClient::rebuild_remap() {
  const std::size_t slots = order_.empty() ? set_markers_.size() : order_.size();
  remap_.assign(slots, -1);
  matched_ = 0;
  for (std::size_t slot = 0; slot < slots; ++slot) {
    if (order_.empty()) {
      remap_[slot] = int32_t(slot);
      ++matched_;
      continue;
    }
    const std::string& wanted = order_[slot];
    for (std::size_t i = 0; i < set_markers_.size(); ++i) {
      const std::string& name = set_markers_[i];
      const bool prefixed = name.size() == set_name_.size() + 1 + wanted.size() &&
                            name.compare(0, set_name_.size(), set_name_) == 0 &&
                            (name[set_name_.size()] == '_' || name[set_name_.size()] == ':') &&
                            name.compare(set_name_.size() + 1, std::string::npos, wanted) == 0;
      if (name == wanted || prefixed) {
        remap_[slot] = int32_t(i);
        ++matched_;
        break;
      }
    }
  }
  latest_.markers.assign(slots * 3, kNaN);
  missing_.assign(slots * 3, kNaN);
  has_frame_ = false;
}

// Duplicates and reordered frames are dropped (false); gaps and restarts are counted.
bool NatNetClient::accept_frame_number(int32_t frame_number) {
  if (!has_frame_) return true;
  const int64_t last = latest_.frame_number;
  const int64_t number = frame_number;
  const double rate = frame_rate_hz();
  const int64_t restart_span = std::max<int64_t>(120, int64_t(2.0 * (rate > 0.0 ? rate : 60.0)));
  if (number == last) {
    ++counters_.duplicates;
    return false;
  }
  if (number < last) {
    if (last - number <= restart_span) {
      ++counters_.reordered;
      return false;
    }
    ++counters_.restarts;
  } else if (number > last + 1) {
    counters_.dropped += uint64_t(number - last - 1);
    ++counters_.gap_events;
  }
  return true;
}

// The set's markers into latest_.markers in the output order and units; returns how many of
// the mapped ones are missing.
uint32_t NatNetClient::write_markers(const natnet::FrameView& frame,
                                     const natnet::MarkerSetView& set) {
  // Occlusion from the labeled list of the set's model.
  bool labeled_any = false;
  if (model_id_ >= 0) {
    std::fill(labeled_seen_.begin(), labeled_seen_.end(), uint8_t(0));
    for (uint32_t i = 0; i < frame.labeled_count; ++i) {
      const natnet::LabeledMarker m = frame.labeled_marker(i);
      if (m.model_id() != uint16_t(model_id_)) continue;
      const int32_t index =
          m.marker_id() < labeled_index_.size() ? labeled_index_[m.marker_id()] : -1;
      if (index < 0) continue;
      labeled_any = true;
      labeled_seen_[std::size_t(index)] = m.occluded() ? 2 : 1;
    }
  }

  uint32_t occluded = 0;
  float* out = latest_.markers.data();
  for (std::size_t slot = 0; slot < remap_.size(); ++slot) {
    const int32_t index = remap_[slot];
    float xyz[3] = {kNaN, kNaN, kNaN};
    bool present = false;
    if (index >= 0) {
      set.marker(std::size_t(index), xyz);
      present = std::isfinite(xyz[0]) && std::isfinite(xyz[1]) && std::isfinite(xyz[2]) &&
                !(xyz[0] == 0.0f && xyz[1] == 0.0f && xyz[2] == 0.0f);
      if (present && labeled_any && labeled_seen_[std::size_t(index)] != 1) present = false;
    }
    if (present) {
      out[slot * 3 + 0] = xyz[0] * scale_;
      out[slot * 3 + 1] = xyz[1] * scale_;
      out[slot * 3 + 2] = xyz[2] * scale_;
      // A huge coordinate overflows in the output units (3e38 m in mm): missing, not infinite.
      present = std::isfinite(out[slot * 3 + 0]) && std::isfinite(out[slot * 3 + 1]) &&
                std::isfinite(out[slot * 3 + 2]);
    }
    if (!present) {
      out[slot * 3 + 0] = out[slot * 3 + 1] = out[slot * 3 + 2] = kNaN;
      if (index >= 0) ++occluded;
    }
  }
  return occluded;
}

// Decodes a frame in the server's layout, counting a failure (false) or the suffix's form.
bool NatNetClient::decode_frame(const uint8_t* payload, std::size_t size,
                                natnet::FrameView& frame) {
  const natnet::DecodeStatus status = natnet::decode_frame(payload, size, layout_, frame);
  if (status != natnet::DecodeStatus::ok) {
    ++(status == natnet::DecodeStatus::truncated ? counters_.truncated : counters_.malformed);
    return false;
  }
  ++(frame.has_precision_timestamp ? counters_.with_precision_timestamp
                                   : counters_.without_precision_timestamp);
  return true;
}

void NatNetClient::on_frame(const uint8_t* payload, std::size_t size, Clock::time_point now) {
  natnet::FrameView frame;
  if (!has_server_info_ || !has_models_ || state_ != NatNetState::streaming) {
    // Decode anyway when the layout is known, so junk is counted as junk.
    if (has_server_info_) {
      if (!decode_frame(payload, size, frame)) return;
      if (frame.models_changed() && !models_wanted_) request_models(now);
    }
    ++counters_.before_models;
    return;
  }
  if (!decode_frame(payload, size, frame)) return;
  natnet::MarkerSetView set;
  if (!frame.find_marker_set(set_name_, set) || set.marker_count != set_markers_.size()) {
    ++counters_.model_mismatch;
    if (!models_wanted_) request_models(now);
    return;
  }
  if (frame.models_changed() && !models_wanted_) request_models(now);

  if (!accept_frame_number(frame.frame_number)) return;
  const uint32_t occluded = write_markers(frame, set);
  if (has_frame_) {
    const double period = seconds(now - last_arrival_);
    if (period > 0.0 && period < 1.0)
      measured_period_ = measured_period_ > 0.0 ? 0.9 * measured_period_ + 0.1 * period : period;
  }
  last_arrival_ = now;
  latest_.frame_number = frame.frame_number;
  latest_.timestamp = frame.timestamp;
  latest_.occluded = occluded;
  latest_.arrival = now;
  counters_.occluded += occluded;
  ++counters_.frames;
  latest_.sequence = counters_.frames;
  has_frame_ = true;
}

double NatNetClient::stale_seconds() const {
  const double rate = frame_rate_hz();
  return std::max(0.1, rate > 0.0 ? 3.0 / rate : 0.0);
}

bool NatNetClient::is_stale(Clock::time_point now) const {
  return !has_frame_ || seconds(now - latest_.arrival) > stale_seconds();
}

double NatNetClient::seconds_since_frame(Clock::time_point now) const {
  return has_frame_ ? seconds(now - latest_.arrival) : std::numeric_limits<double>::infinity();
}

const float* NatNetClient::markers_for_solve(Clock::time_point now) const {
  if (latest_.markers.empty()) return nullptr;
  return is_stale(now) ? missing_.data() : latest_.markers.data();
}

std::string NatNetClient::status_line(Clock::time_point now) const {
  char text[512];
  const NatNetCounters& c = counters_;
  std::snprintf(text, sizeof text,
                "natnet %s%s  %s  set %s %zu/%zu markers  frame %d  %.0f Hz  frames %llu lost %llu "
                "occluded %llu  bad %llu/%llu foreign %llu  precision timestamp %llu/%llu",
                server_address().c_str(), options_.multicast ? " (multicast)" : "",
                has_server_info_ ? server_description().c_str() : natnet_state_name(state_),
                set_name_.empty() ? "-" : set_name_.c_str(), matched_, remap_.size(),
                latest_.frame_number, frame_rate_hz(), (unsigned long long)c.frames,
                (unsigned long long)c.dropped, (unsigned long long)latest_.occluded,
                (unsigned long long)c.truncated, (unsigned long long)c.malformed,
                (unsigned long long)c.foreign, (unsigned long long)c.with_precision_timestamp,
                (unsigned long long)c.without_precision_timestamp);
  std::string line = text;
  if (state_ == NatNetState::streaming && is_stale(now) && has_frame_) {
    std::snprintf(text, sizeof text, "  STALLED %.1f s", seconds_since_frame(now));
    line += text;
  }
  if (!message_.empty()) line += "  " + message_;
  return line;
}

}  // namespace romface::tools
