// The designer's loop, GL-free (the tuning panel calls it; tests drive it headless): the mapping
// as a MappingDocument (edited value by value in its own text), every edit bound into the host's
// rig on the same frame, undo/redo for the file and per bone, an atomic save, and hot reload of
// the mapping and profile files when they change on disk. A mapping the runtime refuses (an edit
// that puts min above max, a file saved half-typed) leaves the last good one solving and says why
// in error(): file, JSON path and message.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "mapping_document.h"

namespace romface_viewer {

class RuntimeHost;

class MappingTuner {
 public:
  // The host must have been opened with these files. False with `error` if the mapping does not
  // read as a document.
  bool open(RuntimeHost& host, const std::string& mapping_path, const std::string& profile_path,
            std::string& error);

  const romface::pipeline::MappingDocument& document() const { return *document_; }
  RuntimeHost& host() { return *host_; }
  const std::string& mapping_path() const { return mapping_path_; }
  // The last load or bind error, "" when the rig solves the document as it is.
  const std::string& error() const { return error_; }
  // What the last reload from disk did ("reloaded M.json at 12:03:04"), for the panel.
  const std::string& status() const { return status_; }

  // Entries of the mapping's "bones" array.
  size_t entry_count() const;
  std::string entry_bone(size_t entry) const;
  bool entry_rotational(size_t entry) const;  // "drive": "rotation" or "both"
  size_t entry_channel_count(size_t entry) const;
  // The entry that drives skeleton bone `name`, or SIZE_MAX.
  size_t entry_of_bone(const std::string& name) const;
  std::optional<double> number(const std::string& pointer) const {
    return document_->number(pointer);
  }
  std::optional<std::string> string(const std::string& pointer) const {
    return document_->string(pointer);
  }

  // Edits, bound at once: true when the value changed. The rig takes it or keeps the last good
  // mapping (error() says why); either way the document holds the edit, to be fixed or undone.
  // `merge`: one undo step with the last edit of the same value (a slider being dragged).
  bool set_limit(size_t entry, bool max, int axis, double value, bool merge = false);
  bool set_angle(size_t entry, size_t channel, bool max, double degrees, bool merge = false);
  bool set_method(size_t entry, const std::string& method);  // "": the mapping's default
  bool set_gain(size_t entry, double gain, bool merge = false);
  bool set_saturation(size_t entry, const std::string& type, double knee);  // knee: soft only
  bool undo();
  bool redo();
  bool undo_entry(size_t entry);
  bool redo_entry(size_t entry);

  // Writes the document to the mapping file atomically (a temporary beside it, then a rename).
  bool save(std::string& error);
  bool modified() const { return document_->modified(); }

  // Hot reload: reloads what changed on disk since the last look (modification time or size;
  // `force`: both files regardless). Returns true when it reloaded or tried to (see error()).
  // A mapping changed on disk while the document has unsaved edits is not reloaded: conflict()
  // says so, the edits stay; save() then writes them over the file, revert() loads the file.
  bool poll_files(bool force = false);
  // "" or what the file on disk and the unsaved edits disagree on, for the panel.
  const std::string& conflict() const { return conflict_; }
  // Loads the mapping file as it is on disk, dropping unsaved edits and their history. False when
  // the file cannot be read or the runtime refuses it (error() says why; nothing is dropped).
  bool revert();

 private:
  struct Stamp {
    std::filesystem::file_time_type time{};
    std::uintmax_t size = 0;
    bool operator==(const Stamp& other) const { return time == other.time && size == other.size; }
  };
  static Stamp stamp_of(const std::string& path);
  bool bind();  // the document into the host's rig
  bool edited(bool changed);
  bool load_text(const std::string& text);  // a document and rig from the file's text
  static std::string entry_pointer(size_t entry) { return "/bones/" + std::to_string(entry); }

  RuntimeHost* host_ = nullptr;
  std::string mapping_path_, profile_path_;
  std::unique_ptr<romface::pipeline::MappingDocument> document_;
  Stamp mapping_stamp_, profile_stamp_;
  std::string error_, status_, conflict_;
};

}  // namespace romface_viewer
