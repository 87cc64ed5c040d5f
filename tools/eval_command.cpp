// `eval`: a cloud against a reference surface (placeholder until eval.hpp lands).
#include "cli_support.hpp"
#include "commands.hpp"

#include <pointjet/errors.hpp>

#include <memory>

namespace pointjet::cli {

void register_eval_command(CLI::App& app, CommandRegistry& registry, GlobalOptions& global) {
  auto input = std::make_shared<std::string>();
  auto reference = std::make_shared<std::string>();
  CLI::App* sub = app.add_subcommand("eval", "Measure a cloud against a reference surface");
  sub->add_option("input", *input, "Point cloud")->required();
  sub->add_option("reference", *reference, "Reference surface")->required();
  add_quiet_flag(sub, global);
  registry.add(sub, [input] () -> int {
    throw InputError(*input + ": eval needs the evaluation library (not yet built)");
  });
}

}  // namespace pointjet::cli
