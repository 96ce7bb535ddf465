#include "runtime_host.h"

#include "live_source.h"
#include "take_source.h"

namespace romface_viewer {

bool RuntimeHost::open(const ViewerOptions& options, std::string& warning, std::string& error) {
  const romface_method method = method_from_option(options.method);
  romface_method compare = method_from_option(options.compare_method);
  if (options.compare_method.empty())
    compare = method == ROMFACE_METHOD_ROM_THESIS ? ROMFACE_METHOD_ROM : ROMFACE_METHOD_ROM_THESIS;
  if (!driver_.create(options.profile_path, options.mapping_path, skeleton_.desc(), method, compare,
                      error, options.refine))
    return false;
  const double metres_per_unit = romface_profile_metres_per_unit(driver_.profile());
  if (options.live()) {
    if (!options.natnet_address.empty()) {
      NatNetSourceOptions natnet;
      natnet.address = options.natnet_address;
      natnet.marker_set = options.marker_set;
      natnet.local = options.natnet_local;
      natnet.multicast_group = options.natnet_multicast;
      source_ = open_natnet_source(natnet, driver_.rig(), metres_per_unit, error);
    } else {
      source_ = open_live_source(options.listen_address, driver_.rig(), metres_per_unit, error);
    }
    if (!source_) return false;
    live_markers_.resize(driver_.marker_count() * 3);
    live_prepared_.resize(driver_.marker_count() * 3);
  } else if (!open_take(options, options.take_path, warning, error)) {
    return false;
  }
  // Rig markers are the profile's, in its order.
  rest_markers_.resize(driver_.marker_count() * 3);
  for (size_t marker = 0; marker < driver_.marker_count(); ++marker)
    romface_profile_marker_range(driver_.profile(), marker, &rest_markers_[marker * 3], nullptr,
                                 nullptr);
  return true;
}

bool RuntimeHost::open_take(const ViewerOptions& options, const std::string& path,
                            std::string& warning, std::string& error) {
  romface::tools::TakeReadOptions read_options;
  read_options.subject = options.subject;
  read_options.rate_from = options.rate_from == "time" ? romface::tools::RateSource::time
                                                       : romface::tools::RateSource::header;
  read_options.origin_is_missing = !options.keep_origin;
  const double metres_per_unit = romface_profile_metres_per_unit(driver_.profile());
  std::unique_ptr<FrameSource> source =
      open_take_source(path, driver_.rig(), metres_per_unit, warning, error, read_options);
  if (!source) return false;
  playback_.reset();
  timeline_.reset();
  source_ = std::move(source);
  take_path_ = path;
  timeline_ = std::make_unique<Timeline>(*source_);
  timeline_->set_speed(options.speed);
  timeline_->set_loop(options.loop);
  playback_ = std::make_unique<TakePlayback>(*source_, driver_);
  driver_.reset();  // a new take: no history from the last one
  frames_solved_ = 0;
  return true;
}

bool RuntimeHost::reload_mapping(const std::string& mapping_text, const std::string& source,
                                 std::string& error) {
  if (!driver_.rebuild_mapping(mapping_text, source, error)) return false;
  if (playback_) {
    playback_->invalidate();
    playback_->show(timeline_->frame());
    frames_solved_ = playback_->frames_solved();
  }
  return true;
}

bool RuntimeHost::reload_profile(const std::string& profile_path, std::string& error) {
  if (!driver_.rebuild_profile(profile_path, error)) return false;
  for (size_t marker = 0; marker < driver_.marker_count(); ++marker)
    romface_profile_marker_range(driver_.profile(), marker, &rest_markers_[marker * 3], nullptr,
                                 nullptr);
  if (playback_) {
    playback_->invalidate();
    playback_->show(timeline_->frame());
    frames_solved_ = playback_->frames_solved();
  }
  return true;
}

bool RuntimeHost::set_smoothing(const romface_smoothing_desc& smoothing, std::string& error) {
  if (!driver_.set_smoothing(smoothing, error)) return false;
  if (playback_) {
    playback_->invalidate();
    playback_->show(timeline_->frame());
    frames_solved_ = playback_->frames_solved();
  }
  return true;
}

void RuntimeHost::update(double wall_seconds) {
  if (live()) {
    double time = 0.0;
    frames_solved_ = 0;
    if (source_->poll(live_markers_.data(), time)) {
      driver_.solve(live_markers_.data(), time, source_->frame_flags());
      driver_.prepare(live_markers_.data(), source_->frame_flags(), live_prepared_.data());
      frames_solved_ = 1;
    }
    return;
  }
  timeline_->advance(wall_seconds);
  playback_->show(timeline_->frame());
  frames_solved_ = playback_->frames_solved();
}

void RuntimeHost::show_time(double time) {
  timeline_->seek(time);
  playback_->show(timeline_->frame());
  frames_solved_ = playback_->frames_solved();
}

const std::vector<float>& RuntimeHost::prepared_markers() const {
  return live() ? live_prepared_ : playback_->prepared_markers();
}

}  // namespace romface_viewer
