// Internal helpers shared by the runtime's translation units: allocator resolution, one-block
// object layout, error reporting, name suggestions. Nothing here is public.
#pragma once

#include <cstdarg>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "romface/romface.h"

namespace romface {

// ---- allocation -----------------------------------------------------------------------------

// The allocator an object was created with, defaults resolved (malloc/free) in one place.
struct Allocator {
  void* (*allocate)(size_t size, size_t alignment, void* user_data);
  void (*deallocate)(void* ptr, void* user_data);
  void* user_data;

  void* alloc(size_t size, size_t alignment) const { return allocate(size, alignment, user_data); }
  void free(void* ptr) const {
    if (ptr) deallocate(ptr, user_data);
  }
};

// Resolves a user allocator; any missing callback means both default (malloc/free).
Allocator resolve_allocator(const romface_allocator* user);

// Plans the layout of one allocation holding an object and all its arrays. Usage:
//   Layout layout; size_t header = layout.add<Foo>(1); size_t names = layout.add<char>(n);
//   Block block(allocator, layout);  Foo* foo = block.at<Foo>(header);
class Layout {
 public:
  template <typename T>
  size_t add(size_t count) {
    return add_bytes(sizeof(T) * count, alignof(T) < 16 ? 16 : alignof(T));
  }
  size_t add_bytes(size_t bytes, size_t alignment) {
    size_ = (size_ + alignment - 1) & ~(alignment - 1);
    const size_t offset = size_;
    size_ += bytes;
    return offset;
  }
  size_t size() const { return size_ == 0 ? 16 : size_; }

 private:
  size_t size_ = 0;
};

// Copies a string into a planned char array (count = strlen + 1) and returns it.
inline char* copy_string(char* dst, const std::string& src) {
  std::memcpy(dst, src.c_str(), src.size() + 1);
  return dst;
}

// ---- errors -----------------------------------------------------------------------------------

// Builds an error message "<source>: <path>: <text>" into `error` (which may be NULL) and
// returns `code`. `path` may be empty. `line`/`column` 0 when unknown.
romface_result fail(romface_error* error, romface_result code, const std::string& source,
                    const std::string& path, int line, int column, const char* format, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 7, 8)))
#endif
    ;

// Marks `error` (may be NULL) as success.
void succeed(romface_error* error);

// The longest name (and candidate) a suggestion is looked for: longer ones are not typos of a
// name, and the distance costs length squared.
constexpr size_t kMaxSuggestedLength = 256;

// The index of the closest of `candidates` to `name` (case-insensitive edit distance), or
// SIZE_MAX if none is close enough to be a useful suggestion (the rule of romface_suggest_name).
size_t suggest_index(const std::string& name, const std::vector<std::string>& candidates);

// The closest of `candidates` to `name`, or "" (see suggest_index).
std::string suggest(const std::string& name, const std::vector<std::string>& candidates);

// " (did you mean \"X\"?)" or "" when there is no good suggestion.
std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates);

// Reads a whole file; false (with errno-based text in `why`) if it cannot be read.
bool read_file(const char* path, std::string& out, std::string& why);

// The file name part of a path ("a/b/mapping.json" -> "mapping.json"): used in messages so they
// stay short and name the file the user typed.
std::string source_name_for_path(const char* path);

// Units: "mm" -> 0.001, "cm" -> 0.01, "m" -> 1; 0 if unknown.
double metres_per_unit(const char* units);

}  // namespace romface
