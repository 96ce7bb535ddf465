// `romface mapping check MAPPING.json --model MODEL.glb [--profile PROFILE.json] [--json]`: every
// problem of a mapping against a model (and a profile), each with its JSON path: the runtime's
// checker (its loader's rules, then binding to the model's skeleton and the profile's markers)
// and the command's advice (mapping_check.h).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "command.h"
#include "gltf_model.h"
#include "mapping_check.h"
#include "mapping_json.h"
#include "romface/romface.h"
#include "runtime_skeleton.h"

namespace romface::cli {
namespace {

struct CheckCommandOptions {
  std::string mapping;
  std::string model;
  std::string profile;
  bool json = false;
  bool verbose = false;
};

struct ProfileHandle {
  romface_profile* profile = nullptr;
  ~ProfileHandle() { romface_profile_destroy(profile); }
};

int run_check(const CheckCommandOptions& options) {
  const std::string text = read_input_file(options.mapping);
  romface_gltf::GltfModel model;
  std::string model_error;
  if (!romface_gltf::load_gltf_model(options.model, model, model_error))
    throw DataError{model_error};
  const romface_gltf::RuntimeSkeleton skeleton(model);

  std::vector<Problem> problems;
  ProfileHandle profile;
  std::string profile_text;
  if (!options.profile.empty()) {
    romface_error error{};
    if (romface_profile_load_file(options.profile.c_str(), nullptr, &profile.profile, &error) !=
        ROMFACE_OK)
      problems.push_back(Problem{Severity::error, error.path, error.message, true});
    else profile_text = read_input_file(options.profile);  // its stable and jaw markers
  }
  CheckOptions check;
  check.skeleton = &skeleton.desc();
  check.profile = profile.profile;
  check.verbose = options.verbose;
  check.model = &model;
  check.profile_text = &profile_text;
  check.profile_path = options.profile;
  const std::vector<Problem> found = check_mapping_text(text, options.mapping, check);
  problems.insert(problems.end(), found.begin(), found.end());

  const auto count = [&problems](Severity severity) {
    size_t n = 0;
    for (const Problem& p : problems) n += p.severity == severity ? 1 : 0;
    return n;
  };
  const size_t errors = count(Severity::error), warnings = count(Severity::warning),
               infos = count(Severity::info);

  if (options.json) {
    OrderedJson out;
    out["errors"] = errors;
    out["warnings"] = warnings;
    out["problems"] = OrderedJson::array();
    for (const Problem& p : problems)
      out["problems"].push_back(OrderedJson{
          {"severity", severity_name(p.severity)}, {"path", p.path}, {"message", p.message}});
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    for (const Problem& p : problems) {
      if (p.verbatim) std::printf("%s: %s\n", severity_name(p.severity), p.message.c_str());
      else
        std::printf("%s: %s: %s%s%s\n", severity_name(p.severity), options.mapping.c_str(),
                    p.path.c_str(), p.path.empty() ? "" : ": ", p.message.c_str());
    }
    std::string verdict;
    if (errors == 0)
      verdict = options.profile.empty()
                    ? "; loads in the runtime (give --profile to bind it to the skeleton too)"
                    : "; loads in the runtime and binds to the skeleton of " + options.model;
    std::printf("%s: %zu error%s, %zu warning%s, %zu info%s\n", options.mapping.c_str(), errors,
                errors == 1 ? "" : "s", warnings, warnings == 1 ? "" : "s", infos, verdict.c_str());
  }
  return errors > 0 ? kExitData : kExitOk;
}

const Registration registration(410, "mapping", [](CLI::App& app) {
  CLI::App& group = mapping_group(app);
  CLI::App* sub = group.add_subcommand(
      "check",
      "List every problem of a mapping against a model (and a profile), then run it "
      "through the runtime");
  const std::string far_mm = std::to_string(int(std::lround(kFarFromSkin * 1000.0)));
  sub->footer(
      "Problems, each with its JSON path: JSON syntax (line:column), format and version, "
      "unknown keys, wrong types and values, unknown bones (not skin joints of the model) and "
      "markers (not in the profile) with a suggestion, min > max, rotational bones without "
      "angle limits, bones driven twice, model-space limits that do not contain the bone's "
      "rest position, local limits not containing 0 (errors); locked axes, driven bones that "
      "move no skin (no vertex weighted to them) and, with --profile (its rest markers "
      "registered onto the model as `mapping suggest` registers them), markers far from the "
      "skin their bone moves (more than " +
      far_mm +
      " mm from its weighted centre, or than that skin's RMS radius if larger) while another "
      "driven bone's skin is a third nearer or more; of the \"attachments\" (as `mapping attach` "
      "judges them), a marker registered more than 5 mm from the skin, a position more than 5 mm "
      "from the model's rest skin, a marker (but the profile's stable ones) on skin no driven "
      "bone moves (warnings); markers driving several bones "
      "and, with --verbose, model bones the mapping does not drive (info). With no error, the "
      "mapping is loaded by the runtime and, with --profile, bound to the model's skeleton; "
      "any runtime error is reported verbatim. Exit 1 if any error.");
  auto options = std::make_shared<CheckCommandOptions>();
  sub->add_option("mapping", options->mapping, "Mapping JSON to check")->required();
  sub->add_option("--model", options->model, "Skinned glTF model (.glb or .gltf)")->required();
  sub->add_option("--profile", options->profile,
                  "Performance profile JSON: check marker names and bind the rig");
  sub->add_flag("--json", options->json,
                "Print one JSON object {errors, warnings, problems: [{severity, path, message}]}");
  sub->add_flag("-v,--verbose", options->verbose,
                "Also list the model's bones that the mapping does not drive");
  return Command{sub, [options] { return run_check(*options); }};
});

}  // namespace
}  // namespace romface::cli
