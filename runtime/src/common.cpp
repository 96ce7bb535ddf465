// Allocator defaults, error formatting, name suggestions, file reading.
#include "common.h"

#include "json_text.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>

namespace romface {

namespace {
void* default_allocate(size_t size, size_t alignment, void*) {
  if (alignment < alignof(std::max_align_t)) alignment = alignof(std::max_align_t);
  size = (size + alignment - 1) & ~(alignment - 1);
  return std::aligned_alloc(alignment, size);
}
void default_deallocate(void* ptr, void*) { std::free(ptr); }

// Optimal string alignment distance: insertions, deletions, substitutions and swaps of two
// neighbouring letters ("modle" -> "model") each cost 1; letters compare case-insensitively.
// Only distances up to `limit` matter: anything further returns limit + 1, found early (the
// lengths alone, or a row whose every cell is past the limit: row minima never decrease). Three
// rows of b.size() + 1 cells in `rows`, reused from one candidate to the next.
size_t edit_distance_within(const std::string& a, const std::string& b, size_t limit,
                            std::vector<size_t>& rows) {
  const size_t longer = std::max(a.size(), b.size()), shorter = std::min(a.size(), b.size());
  if (longer - shorter > limit) return limit + 1;
  const auto same = [](char x, char y) {
    return std::tolower(static_cast<unsigned char>(x)) ==
           std::tolower(static_cast<unsigned char>(y));
  };
  const size_t w = b.size() + 1;
  rows.assign(3 * w, 0);
  size_t* before = rows.data();  // row i - 2
  size_t* above = before + w;    // row i - 1
  size_t* row = above + w;       // row i
  for (size_t j = 0; j < w; ++j) above[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    row[0] = i;
    size_t row_min = i;
    for (size_t j = 1; j < w; ++j) {
      size_t best = std::min(
          {above[j] + 1, row[j - 1] + 1, above[j - 1] + (same(a[i - 1], b[j - 1]) ? 0 : 1)});
      if (i > 1 && j > 1 && same(a[i - 1], b[j - 2]) && same(a[i - 2], b[j - 1]))
        best = std::min(best, before[j - 2] + 1);
      row[j] = best;
      row_min = std::min(row_min, best);
    }
    if (row_min > limit) return limit + 1;
    size_t* const oldest = before;
    before = above;
    above = row;
    row = oldest;
  }
  return std::min(above[b.size()], limit + 1);
}
}  // namespace

Allocator resolve_allocator(const romface_allocator* user) {
  if (user && user->allocate && user->deallocate)
    return Allocator{user->allocate, user->deallocate, user->user_data};
  return Allocator{default_allocate, default_deallocate, nullptr};
}

romface_result fail(romface_error* error, romface_result code, const std::string& source,
                    const std::string& path, int line, int column, const char* format, ...) {
  if (!error) return code;
  error->code = code;
  error->line = line;
  error->column = column;
  const size_t path_length = std::min(path.size(), sizeof error->path - 1);
  std::memcpy(error->path, path.data(), path_length);
  error->path[path_length] = '\0';
  char what[sizeof error->message];
  va_list args;
  va_start(args, format);
  std::vsnprintf(what, sizeof what, format, args);
  va_end(args);
  const std::string message = json_text::located_message(source, line, column, path, what);
  const size_t n = std::min(message.size(), sizeof error->message - 1);
  std::memcpy(error->message, message.data(), n);
  error->message[n] = '\0';
  return code;
}

void succeed(romface_error* error) {
  if (!error) return;
  error->code = ROMFACE_OK;
  error->line = 0;
  error->column = 0;
  error->path[0] = '\0';
  error->message[0] = '\0';
}

size_t suggest_index(const std::string& name, const std::vector<std::string>& candidates) {
  // Close enough: at most a third of the name's length (and at least 1 edit) away. Empty names
  // and candidates, and those past kMaxSuggestedLength bytes (not a typo of a name), get none,
  // so the cost stays bounded.
  size_t best = SIZE_MAX;
  if (name.empty() || name.size() > kMaxSuggestedLength) return best;
  size_t limit = std::max<size_t>(1, name.size() / 3);
  std::vector<size_t> rows;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const std::string& candidate = candidates[i];
    if (candidate.empty() || candidate.size() > kMaxSuggestedLength) continue;
    const size_t d = edit_distance_within(name, candidate, limit, rows);
    if (d > limit) continue;
    best = i;  // the first of the closest: later ones must be strictly closer
    if (d == 0) break;
    limit = d - 1;
  }
  return best;
}

std::string suggest(const std::string& name, const std::vector<std::string>& candidates) {
  const size_t best = suggest_index(name, candidates);
  return best == SIZE_MAX ? std::string() : candidates[best];
}

std::string did_you_mean(const std::string& name, const std::vector<std::string>& candidates) {
  const std::string best = suggest(name, candidates);
  return best.empty() ? std::string() : " (did you mean \"" + best + "\"?)";
}

bool read_file(const char* path, std::string& out, std::string& why) {
  std::FILE* file = std::fopen(path, "rb");
  if (!file) {
    why = std::strerror(errno);
    return false;
  }
  out.clear();
  char buffer[1 << 16];
  size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) out.append(buffer, n);
  const bool ok = !std::ferror(file);
  if (!ok) why = std::strerror(errno);
  std::fclose(file);
  return ok;
}

std::string source_name_for_path(const char* path) {
  const std::string p = path ? path : "";
  const size_t slash = p.find_last_of("/\\");
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

double metres_per_unit(const char* units) {
  if (!units) return 0.0;
  if (std::strcmp(units, "mm") == 0) return 0.001;
  if (std::strcmp(units, "cm") == 0) return 0.01;
  if (std::strcmp(units, "m") == 0) return 1.0;
  return 0.0;
}

}  // namespace romface

extern "C" int32_t romface_suggest_name(const char* name, const char* const* candidates,
                                        size_t count) {
  if (!name || !candidates) return -1;
  try {
    std::vector<std::string> names;
    std::vector<int32_t> index;
    for (size_t i = 0; i < count; ++i)
      if (candidates[i]) {
        names.emplace_back(candidates[i]);
        index.push_back(int32_t(i));
      }
    const size_t best = romface::suggest_index(name, names);
    if (best != SIZE_MAX) return index[best];
  } catch (...) {
  }
  return -1;
}
