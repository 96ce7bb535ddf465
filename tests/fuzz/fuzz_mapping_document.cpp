// libFuzzer target: the tuning panel's mapping document (editor_tools/pipeline/mapping_document.h)
// on any bytes. Text that is not a JSON object is refused with a DataError naming the file;
// otherwise a dozen edits (set an existing value, insert a missing key, remove a member, at
// pointers taken from the document and from the input's bytes) each leave JSON that parses and
// reads the edited value back; undoing them all gives the input back byte for byte, redoing them
// all gives the edited text again. Any other exception is a crash. Seeds: the mappings
// (make_seeds.sh, as fuzz_mapping_tools).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "errors.h"
#include "fuzz_support.h"
#include "mapping_document.h"

namespace pipeline = romface::pipeline;

namespace {

std::string escaped(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

// Pointers of the document's values (depth first, at most 24), and for each object a key it
// lacks.
void collect(const nlohmann::ordered_json& value, const std::string& at,
             std::vector<std::string>& pointers) {
  if (pointers.size() >= 24) return;
  if (value.is_object()) {
    pointers.push_back(at + "/fuzz_new_key");
    for (const auto& [key, member] : value.items()) {
      pointers.push_back(at + "/" + escaped(key));
      collect(member, at + "/" + escaped(key), pointers);
    }
  } else if (value.is_array()) {
    for (size_t i = 0; i < value.size() && i < 4; ++i) {
      pointers.push_back(at + "/" + std::to_string(i));
      collect(value[i], at + "/" + std::to_string(i), pointers);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    std::unique_ptr<pipeline::MappingDocument> doc;
    try {
      doc = std::make_unique<pipeline::MappingDocument>(text, "fuzz.json");
    } catch (const pipeline::DataError& e) {
      FUZZ_CHECK_MSG(e.message.rfind("fuzz.json", 0) == 0, e.message);
      return 0;
    }
    FUZZ_CHECK(doc->text() == text);
    std::vector<std::string> pointers;
    collect(nlohmann::ordered_json::parse(text), "", pointers);
    size_t edits = 0;
    for (size_t i = 0; i < pointers.size() && edits < 12; ++i) {
      const std::string& pointer = pointers[i];
      const std::uint8_t pick = size ? data[i % size] : 0;
      try {
        bool changed = false;
        if (pick % 3 == 0) changed = doc->set_number(pointer, double(pick) / 8.0);
        else if (pick % 3 == 1) changed = doc->set_string(pointer, "fuzz");
        else changed = doc->remove(pointer);
        if (!changed) continue;
        ++edits;
      } catch (const pipeline::DataError& e) {
        FUZZ_CHECK(!e.message.empty());  // no parent to hold it: nothing changed
        continue;
      }
      const nlohmann::json parsed = nlohmann::json::parse(doc->text(), nullptr, false);
      FUZZ_CHECK_MSG(!parsed.is_discarded(), doc->text());
      if (pick % 3 == 0) FUZZ_CHECK(doc->number(pointer) == double(pick) / 8.0);
      else if (pick % 3 == 1) FUZZ_CHECK(doc->string(pointer) == std::string("fuzz"));
      else FUZZ_CHECK(!doc->value_text(pointer));
    }
    const std::string edited = doc->text();
    while (doc->undo()) {
    }
    FUZZ_CHECK_MSG(doc->text() == text, doc->text());
    while (doc->redo()) {
    }
    FUZZ_CHECK_MSG(doc->text() == edited, doc->text());
  } catch (...) {
    romface::fuzz::unexpected_exception("mapping document");
  }
  return 0;
}
