// A mapping file as a designer edits it (the viewer's tuning panel): the text as written, edited
// in place value by value, so saving it keeps everything else byte for byte (key order, unknown
// keys, `_comment` fields, the author's layout) and a diff shows only what changed. Unchanged, it
// saves the very bytes it was loaded from.
//
// Values are addressed by JSON pointer ("/bones/3/limits/min/1"). Setting a value that exists
// rewrites its text; setting a key the object lacks inserts it after the object's last member,
// on its own line with that member's indent when the object spans lines; removing a key takes
// out the member and its separator. Every edit is recorded: undo/redo for the whole file, and per
// bone (the last edit under "/bones/N/").
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace romface::pipeline {

class MappingDocument {
 public:
  // Throws DataError "<source>:<line>:<column>: ..." when `text` is not JSON or not an object,
  // "<source>: <path>: key \"k\" appears twice in the same object" for a duplicated key (the
  // runtime refuses those too; an edit there would have no one place to go).
  MappingDocument(std::string text, std::string source);

  const std::string& text() const { return text_; }
  const std::string& source() const { return source_; }
  bool modified() const { return text_ != saved_; }
  // The text last saved (or loaded): modified() compares with it.
  const std::string& saved_text() const { return saved_; }
  void mark_saved() { saved_ = text_; }

  // The value's JSON text at `pointer`, or nullopt when absent.
  std::optional<std::string> value_text(const std::string& pointer) const;
  // Its number (nullopt when absent or not a number) / string.
  std::optional<double> number(const std::string& pointer) const;
  std::optional<std::string> string(const std::string& pointer) const;
  // Entries of the array (or members of the object) at `pointer`; 0 when absent.
  size_t size(const std::string& pointer) const;

  // Sets `pointer` to the JSON text `json` (a complete value: "0.004", "\"soft\"", "[1, 2]").
  // Its parent must exist and be an object (a key is inserted when absent) or an array (the
  // index must exist). Returns false when nothing changed. Throws DataError when the parent is
  // missing or `json` is not one JSON value.
  // `merge`: when the last edit set this same pointer, it becomes that edit's new value (one
  // undo step for a slider dragged over many frames).
  bool set(const std::string& pointer, const std::string& json, bool merge = false);
  bool set_number(const std::string& pointer, double value, bool merge = false);
  bool set_string(const std::string& pointer, const std::string& value);
  // Removes the object member at `pointer`; false when it is absent.
  bool remove(const std::string& pointer);

  // Whole-file history.
  bool can_undo() const { return !done_.empty(); }
  bool can_redo() const { return !undone_.empty(); }
  bool undo();
  bool redo();
  // Per bone: the last edit under "/bones/<bone>/", undone (or redone) alone.
  bool can_undo_bone(size_t bone) const;
  bool can_redo_bone(size_t bone) const;
  bool undo_bone(size_t bone);
  bool redo_bone(size_t bone);

  // How many numbers render as: the shortest text that reads back as the same double.
  static std::string number_text(double value);

 private:
  // What a removal took out, to put the very bytes back where they were.
  struct Removal {
    size_t index = 0;             // the member's place in its object
    size_t offset_in_parent = 0;  // index 0: where its key started, from the object's '{'
    std::string bytes;            // with its separator
  };
  struct Edit {
    std::string pointer;
    std::optional<std::string> before;  // nullopt: the key was absent
    std::optional<std::string> after;   // nullopt: the key was removed
    Removal removal;                    // after == nullopt
  };
  // Applies `value` (nullopt: remove) at `pointer` to the text, without recording it. A removal
  // fills `removal`.
  void apply(const std::string& pointer, const std::optional<std::string>& value,
             Removal* removal = nullptr);
  // Undoes edit `edit` (a removal: its bytes back in place; else its `before`).
  void revert(const Edit& edit);
  bool record(const std::string& pointer, const std::optional<std::string>& value,
              bool merge = false);
  static bool under_bone(const Edit& edit, size_t bone);

  std::string text_;
  std::string saved_;
  std::string source_;
  std::vector<Edit> done_;
  std::vector<Edit> undone_;
};

}  // namespace romface::pipeline
