// `romface mapping import LEGACY.txt -o MAPPING.json`: the thesis' Appendix B text format to a
// mapping with model-space limits, warning about each quirk the conversion had to resolve.
#include <cstdio>

#include "cli_io.h"
#include "command.h"
#include "legacy_mapping.h"
#include "mapping_json.h"
#include "method_names.h"
#include "output_set.h"
#include "romface/romface.h"

namespace romface::cli {
namespace {

struct ImportOptions {
  std::string input;
  std::string output;
  std::string method = "rom_thesis";
  std::string name;
};

int run_import(const ImportOptions& options) {
  if (first_non_text_byte(options.name) != std::string::npos)
    throw UsageError{"--name " + in_quotes(options.name) +
                     ": a name is UTF-8 text without control characters"};
  OutputSet outputs({options.input});
  outputs.add(options.output);
  const std::string text = read_input_file(options.input);
  const std::vector<LegacyBone> bones = parse_legacy_mapping(text, options.input);
  LegacyImport imported = import_legacy_mapping(bones, options.input, options.method);
  if (!options.name.empty()) imported.mapping["name"] = options.name;
  const std::string json = dump_mapping_json(imported.mapping);

  // What we write must load in the runtime.
  romface_load_desc desc{};
  desc.source_name = options.output.c_str();
  romface_mapping* mapping = nullptr;
  romface_error error{};
  if (romface_mapping_load_memory(json.data(), json.size(), &desc, &mapping, &error) != ROMFACE_OK)
    throw DataError{std::string("the converted mapping does not load: ") + error.message};
  romface_mapping_destroy(mapping);

  for (const std::string& warning : imported.warnings)
    std::fprintf(stderr, "warning: %s\n", warning.c_str());
  outputs.write(options.output, json);
  outputs.commit();
  size_t positional = 0;
  for (const OrderedJson& bone : imported.mapping["bones"])
    if (bone["drive"] == "position") ++positional;
  std::printf("wrote %s: %zu bones (%zu positional, %zu rotational), %zu warning%s\n",
              options.output.c_str(), bones.size(), positional, bones.size() - positional,
              imported.warnings.size(), imported.warnings.size() == 1 ? "" : "s");
  return kExitOk;
}

const Registration registration(400, "mapping", [](CLI::App& app) {
  CLI::App& group = mapping_group(app);
  CLI::App* sub = group.add_subcommand(
      "import", "Convert the thesis' legacy mapping text (Appendix B) to mapping JSON");
  sub->footer(
      "The legacy format: one bone per line, tab-separated BoneNames MarkerNames Positional "
      "Rotational minX maxX minY maxY minZ maxZ (metres, model space), an optional header line. "
      "The mapping gets model-space limits. Warnings: a rotational bone whose mirror (L<->R "
      "name) is positional is imported as positional with its limits; locked axes (min == max); "
      "all-zero limits on a rotational bone (the jaw) give a rotation about x driven by -y whose "
      "angle limits (min_deg, max_deg) must be set. Bad lines are data errors with their line "
      "and column.");
  auto options = std::make_shared<ImportOptions>();
  sub->add_option("legacy", options->input, "Legacy mapping text file")->required();
  sub->add_option("-o,--output", options->output, "Mapping JSON to write")->required();
  sub->add_option("--method", options->method,
                  "Default method of the mapping (rom_thesis reproduces the thesis)")
      ->check(CLI::IsMember(method_names(false)))
      ->capture_default_str();
  sub->add_option("--name", options->name, "The mapping's \"name\" (default: imported from ...)");
  return Command{sub, [options] { return run_import(*options); }};
});

}  // namespace
}  // namespace romface::cli
