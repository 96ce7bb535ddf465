#include "mapping_tuner.h"

#include <chrono>
#include <cstdint>
#include <ctime>
#include <fstream>
#include <sstream>
#include <system_error>

#include "errors.h"
#include "output_set.h"
#include "runtime_host.h"

namespace romface_viewer {
namespace {

bool read_file(const std::string& path, std::string& text) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::ostringstream all;
  all << in.rdbuf();
  text = all.str();
  return true;
}

std::string clock_text() {
  const std::time_t now = std::time(nullptr);
  char text[16];
  std::strftime(text, sizeof text, "%H:%M:%S", std::localtime(&now));
  return text;
}

}  // namespace

MappingTuner::Stamp MappingTuner::stamp_of(const std::string& path) {
  std::error_code code;
  Stamp stamp;
  stamp.time = std::filesystem::last_write_time(path, code);
  stamp.size = std::filesystem::file_size(path, code);
  return stamp;
}

bool MappingTuner::open(RuntimeHost& host, const std::string& mapping_path,
                        const std::string& profile_path, std::string& error) {
  host_ = &host;
  mapping_path_ = mapping_path;
  profile_path_ = profile_path;
  try {
    document_ = std::make_unique<romface::pipeline::MappingDocument>(host.driver().mapping_text(),
                                                                     mapping_path);
  } catch (const romface::pipeline::DataError& e) {
    error = e.message;
    return false;
  }
  mapping_stamp_ = stamp_of(mapping_path_);
  profile_stamp_ = stamp_of(profile_path_);
  return true;
}

size_t MappingTuner::entry_count() const { return document_->size("/bones"); }

std::string MappingTuner::entry_bone(size_t entry) const {
  return document_->string(entry_pointer(entry) + "/bone").value_or("");
}

bool MappingTuner::entry_rotational(size_t entry) const {
  const std::string drive = document_->string(entry_pointer(entry) + "/drive").value_or("position");
  return drive == "rotation" || drive == "both";
}

size_t MappingTuner::entry_channel_count(size_t entry) const {
  return document_->size(entry_pointer(entry) + "/rotation");
}

size_t MappingTuner::entry_of_bone(const std::string& name) const {
  for (size_t entry = 0; entry < entry_count(); ++entry)
    if (entry_bone(entry) == name) return entry;
  return SIZE_MAX;
}

bool MappingTuner::bind() {
  std::string why;
  if (!host_->reload_mapping(document_->text(), mapping_path_, why)) {
    error_ = why;
    return false;
  }
  error_.clear();
  return true;
}

bool MappingTuner::edited(bool changed) {
  if (changed) bind();
  return changed;
}

bool MappingTuner::set_limit(size_t entry, bool max, int axis, double value, bool merge) {
  const std::string pointer =
      entry_pointer(entry) + (max ? "/limits/max/" : "/limits/min/") + std::to_string(axis);
  return edited(document_->set_number(pointer, value, merge));
}

bool MappingTuner::set_angle(size_t entry, size_t channel, bool max, double degrees, bool merge) {
  const std::string pointer = entry_pointer(entry) + "/rotation/" + std::to_string(channel) +
                              (max ? "/max_deg" : "/min_deg");
  return edited(document_->set_number(pointer, degrees, merge));
}

bool MappingTuner::set_method(size_t entry, const std::string& method) {
  const std::string pointer = entry_pointer(entry) + "/method";
  return edited(method.empty() ? document_->remove(pointer)
                               : document_->set_string(pointer, method));
}

bool MappingTuner::set_gain(size_t entry, double gain, bool merge) {
  return edited(document_->set_number(entry_pointer(entry) + "/gain", gain, merge));
}

bool MappingTuner::set_saturation(size_t entry, const std::string& type, double knee) {
  const std::string pointer = entry_pointer(entry) + "/saturation";
  if (type == "soft")
    return edited(
        document_->set(pointer, "{\"type\": \"soft\", \"knee\": " +
                                    romface::pipeline::MappingDocument::number_text(knee) + "}"));
  return edited(document_->set_string(pointer, type));
}

bool MappingTuner::undo() { return edited(document_->undo()); }
bool MappingTuner::redo() { return edited(document_->redo()); }
bool MappingTuner::undo_entry(size_t entry) { return edited(document_->undo_bone(entry)); }
bool MappingTuner::redo_entry(size_t entry) { return edited(document_->redo_bone(entry)); }

bool MappingTuner::save(std::string& error) {
  try {
    romface::pipeline::OutputSet outputs;
    outputs.add(mapping_path_);
    outputs.write(mapping_path_, document_->text());
    outputs.commit();
  } catch (const romface::pipeline::DataError& e) {
    error = e.message;
    return false;
  }
  document_->mark_saved();
  conflict_.clear();
  mapping_stamp_ = stamp_of(mapping_path_);
  status_ = "saved " + mapping_path_ + " at " + clock_text();
  return true;
}

bool MappingTuner::load_text(const std::string& text) {
  try {
    auto document = std::make_unique<romface::pipeline::MappingDocument>(text, mapping_path_);
    std::string why;
    if (!host_->reload_mapping(text, mapping_path_, why)) {
      error_ = why;
      return false;
    }
    document_ = std::move(document);
    error_.clear();
    conflict_.clear();
    status_ = "reloaded " + mapping_path_ + " at " + clock_text();
    return true;
  } catch (const romface::pipeline::DataError& e) {
    error_ = e.message;
    return false;
  }
}

bool MappingTuner::revert() {
  mapping_stamp_ = stamp_of(mapping_path_);
  std::string text;
  if (!read_file(mapping_path_, text)) {
    error_ = mapping_path_ + ": cannot read (the last good mapping keeps solving)";
    return false;
  }
  return load_text(text);
}

bool MappingTuner::poll_files(bool force) {
  bool acted = false;
  const Stamp mapping = stamp_of(mapping_path_);
  if (force || !(mapping == mapping_stamp_)) {
    mapping_stamp_ = mapping;
    acted = true;
    std::string text;
    if (!read_file(mapping_path_, text)) {
      error_ = mapping_path_ + ": cannot read (the last good mapping keeps solving)";
    } else if (document_->modified() && text != document_->saved_text() &&
               text != document_->text()) {
      // Edited here and there: keep the edits, say so; the designer chooses (save or revert).
      conflict_ = mapping_path_ +
                  " changed on disk while it has unsaved edits here: save writes the edits "
                  "over it, revert loads the file and drops them";
    } else if (text != document_->text() || !error_.empty()) {
      load_text(text);
    }
  }
  const Stamp profile = stamp_of(profile_path_);
  if (force || !(profile == profile_stamp_)) {
    profile_stamp_ = profile;
    acted = true;
    std::string why;
    if (host_->reload_profile(profile_path_, why)) {
      status_ = "reloaded " + profile_path_ + " at " + clock_text();
    } else {
      error_ = why;
    }
  }
  return acted;
}

}  // namespace romface_viewer
