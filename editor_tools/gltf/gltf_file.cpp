// load_tinygltf: the one way the tools and the viewer read a glTF file. Everything tinygltf would
// trust is checked before it sees the bytes (tinygltf 2.7.0 forgets a chunk header's 8 bytes when
// it checks the BIN chunk's length, reads an image's buffer view unchecked, and recurses into
// nested extras); what it builds is checked after (check_buffer_bounds).
#include <sys/stat.h>

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <tiny_gltf.h>

#include "gltf_accessor.h"
#include "gltf_readers.h"
#include "json_document.h"

namespace romface_gltf {
namespace {

using Json = nlohmann::json;

constexpr std::uint32_t kChunkJson = 0x4E4F534A;  // "JSON"
constexpr std::uint32_t kChunkBin = 0x004E4942;   // "BIN\0"
constexpr std::size_t kGlbHeader = 12, kChunkHeader = 8;

std::uint32_t le32(const unsigned char* bytes) {
  return std::uint32_t(bytes[0]) | std::uint32_t(bytes[1]) << 8 | std::uint32_t(bytes[2]) << 16 |
         std::uint32_t(bytes[3]) << 24;
}

// The whole of the regular file at `path`; false with "cannot open: <reason>", "is a directory,
// not a file", ... A glTF file and its buffers are under 4 GiB (GLB lengths are 32-bit).
bool read_regular_file(const std::string& path, std::vector<unsigned char>& out,
                       std::string& error) {
  struct stat status {};
  if (::stat(path.c_str(), &status) != 0) {
    error = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  if (S_ISDIR(status.st_mode) || !S_ISREG(status.st_mode)) {  // a FIFO would block the open
    error = S_ISDIR(status.st_mode) ? "is a directory, not a file" : "is not a regular file";
    return false;
  }
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    error = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  const bool regular = ::fstat(fileno(file), &status) == 0 && S_ISREG(status.st_mode);
  const std::uint64_t size = regular ? static_cast<std::uint64_t>(status.st_size) : 0;
  if (!regular || size > UINT32_MAX) {
    std::fclose(file);
    error = !regular
                ? "is not a regular file"
                : "the file has " + std::to_string(size) + " bytes, glTF files are under 4 GiB";
    return false;
  }
  out.resize(static_cast<std::size_t>(size));
  const std::size_t read = out.empty() ? 0 : std::fread(out.data(), 1, out.size(), file);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed || read != out.size()) {
    error = failed ? std::string("cannot read: ") + std::strerror(errno)
                   : "cannot read: the file shrank while it was read";
    return false;
  }
  return true;
}

// tinygltf's file callback for the buffers and images a .gltf names (the same checks).
bool read_external_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                        void*) {
  std::string error;
  if (read_regular_file(path, *out, error)) return true;
  if (err) *err += path + ": " + error;
  return false;
}

std::string chunk_name(std::size_t index, std::size_t offset, std::uint32_t type) {
  char kind[32];
  if (type == kChunkJson) std::snprintf(kind, sizeof kind, "JSON");
  else if (type == kChunkBin) std::snprintf(kind, sizeof kind, "BIN");
  else std::snprintf(kind, sizeof kind, "type 0x%08X", static_cast<unsigned>(type));
  return "GLB chunk " + std::to_string(index) + " (" + kind + ") at byte " + std::to_string(offset);
}

// The GLB container: header (magic, version 2, total length == the file's size), then chunks
// filling the file exactly, each 4-byte aligned, JSON first, BIN (if any) second, any later
// ones of other types. Sets the JSON chunk's place; false naming the chunk and its byte offset.
bool check_glb(const std::vector<unsigned char>& bytes, std::size_t& json_offset,
               std::size_t& json_length, std::string& error) {
  const std::size_t size = bytes.size();
  if (size < kGlbHeader) {
    error = "GLB header: the file has " + std::to_string(size) + " bytes, the header needs 12";
    return false;
  }
  if (le32(&bytes[4]) != 2) {
    error = "GLB header, byte 4: version " + std::to_string(le32(&bytes[4])) +
            ", only version 2 (glTF 2.0) is read";
    return false;
  }
  if (le32(&bytes[8]) != size) {
    error = "GLB header, byte 8: total length " + std::to_string(le32(&bytes[8])) +
            " does not match the file size " + std::to_string(size);
    return false;
  }
  std::size_t index = 0, offset = kGlbHeader;
  for (; offset < size; ++index) {
    if (size - offset < kChunkHeader) {
      error = "GLB chunk " + std::to_string(index) + " at byte " + std::to_string(offset) +
              ": its 8-byte header does not fit in the " + std::to_string(size - offset) +
              " bytes left";
      return false;
    }
    const std::uint32_t length = le32(&bytes[offset]), type = le32(&bytes[offset + 4]);
    const std::string where = chunk_name(index, offset, type) + ": ";
    const std::size_t left = size - offset - kChunkHeader;
    error.clear();
    if (length > left)
      error = where + "length " + std::to_string(length) + " runs " +
              std::to_string(length - left) + " bytes past the end of the file (" +
              std::to_string(size) + " bytes)";
    else if (length % 4 != 0)
      error = where + "length " + std::to_string(length) +
              " is not a multiple of 4 (chunks are 4-byte aligned)";
    else if (index == 0 && type != kChunkJson)
      error = where + "the first chunk must be JSON (type 0x4E4F534A)";
    else if (index == 0 && length == 0) error = where + "the JSON chunk is empty";
    else if (index > 0 && type == kChunkJson) error = where + "a second JSON chunk";
    else if (index == 1 && type != kChunkBin)
      error = where + "the second chunk must be BIN (type 0x004E4942)";
    else if (index > 1 && type == kChunkBin) error = where + "a second BIN chunk";
    if (!error.empty()) return false;
    if (index == 0) {
      json_offset = offset + kChunkHeader;
      json_length = length;
    }
    offset += kChunkHeader + length;
  }
  if (index == 0) {
    error = "GLB: no JSON chunk after the 12-byte header";
    return false;
  }
  return true;
}

// An integer member as tinygltf reads it (an int, cast as tinygltf casts it), or `fallback`.
int tinygltf_int(const Json& object, const char* key, int fallback) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_integer()) return fallback;
  return static_cast<int>(it->get<std::int64_t>());
}

// An unsigned member as tinygltf reads it, or `fallback`.
std::uint64_t tinygltf_unsigned(const Json& object, const char* key, std::uint64_t fallback) {
  const auto it = object.find(key);
  return it != object.end() && it->is_number_unsigned() ? it->get<std::uint64_t>() : fallback;
}

const Json* array_member(const Json& object, const char* key) {
  const auto it = object.find(key);
  return it != object.end() && it->is_array() ? &*it : nullptr;
}

// tinygltf decodes an image held in a buffer view while it loads, reading the view's bytes
// unchecked: such a view must lie inside its buffer's byteLength (the bytes tinygltf holds).
// Indices that do not exist and values of the wrong type are left to tinygltf, which refuses them.
bool check_image_views(const Json& doc, std::string& error) {
  const Json* images = doc.is_object() ? array_member(doc, "images") : nullptr;
  const Json* views = doc.is_object() ? array_member(doc, "bufferViews") : nullptr;
  const Json* buffers = doc.is_object() ? array_member(doc, "buffers") : nullptr;
  if (!images || !views || !buffers) return true;
  for (std::size_t image = 0; image < images->size(); ++image) {
    const Json& entry = (*images)[image];
    const int view = entry.is_object() ? tinygltf_int(entry, "bufferView", -1) : -1;
    if (view < 0 || static_cast<std::size_t>(view) >= views->size()) continue;
    const Json& view_entry = (*views)[static_cast<std::size_t>(view)];
    const int buffer = view_entry.is_object() ? tinygltf_int(view_entry, "buffer", -1) : -1;
    if (buffer < 0 || static_cast<std::size_t>(buffer) >= buffers->size() ||
        !(*buffers)[static_cast<std::size_t>(buffer)].is_object())
      continue;
    const std::string outside = view_outside_buffer(
        static_cast<std::size_t>(view), tinygltf_unsigned(view_entry, "byteOffset", 0),
        tinygltf_unsigned(view_entry, "byteLength", 0), static_cast<std::size_t>(buffer),
        tinygltf_unsigned((*buffers)[static_cast<std::size_t>(buffer)], "byteLength", 0));
    if (!outside.empty()) {
      error = "images[" + std::to_string(image) + "]: " + outside;
      return false;
    }
  }
  return true;
}

// The JSON (a GLB's JSON chunk, `where` naming it, or a .gltf file) parsed as tinygltf will parse
// it, but nested at most json_text::kMaxDepth levels and with every error located.
bool check_json(const char* text, std::size_t size, const std::string& where, std::string& error) {
  Json doc;
  using Builder = romface::json_text::PathTrackingBuilder<Json>;
  Builder builder(doc, Builder::Duplicates::record);
  const romface::json_text::ParseOutcome outcome =
      romface::json_text::parse_document(text, size, builder);
  if (outcome.problem != romface::json_text::ParseProblem::none) {
    error = where + "line " + std::to_string(outcome.line) + ", column " +
            std::to_string(outcome.column) + (outcome.path.empty() ? "" : ", " + outcome.path) +
            ": " + outcome.what;
    return false;
  }
  return check_image_views(doc, error);
}

}  // namespace

bool load_tinygltf(const std::string& path, tinygltf::Model& gltf, std::string& error) {
  std::vector<unsigned char> bytes;
  if (!read_regular_file(path, bytes, error)) return false;
  if (bytes.empty()) {
    error = "the file is empty";
    return false;
  }
  const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
  std::size_t json_offset = 0, json_length = bytes.size();
  if (binary && !check_glb(bytes, json_offset, json_length, error)) return false;
  const std::string where = binary ? chunk_name(0, kGlbHeader, kChunkJson) + ", " : "";
  if (!check_json(reinterpret_cast<const char*>(bytes.data() + json_offset), json_length, where,
                  error))
    return false;

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&tinygltf::FileExists, &tinygltf::ExpandFilePath,
                                              &read_external_file, &tinygltf::WriteWholeFile,
                                              nullptr});
  const std::size_t slash = path.find_last_of('/');
  const std::string base_dir = slash == std::string::npos ? "" : path.substr(0, slash);
  const unsigned size = static_cast<unsigned>(bytes.size());  // < 4 GiB: read_regular_file
  std::string warning;
  const bool loaded =
      binary
          ? loader.LoadBinaryFromMemory(&gltf, &error, &warning, bytes.data(), size, base_dir)
          : loader.LoadASCIIFromString(&gltf, &error, &warning,
                                       reinterpret_cast<const char*>(bytes.data()), size, base_dir);
  if (!loaded) {
    while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
    if (error.empty()) error = "tinygltf could not load the file";
    return false;
  }
  error.clear();
  return check_skin_attributes(gltf, error) && check_buffer_bounds(gltf, error);
}

}  // namespace romface_gltf
