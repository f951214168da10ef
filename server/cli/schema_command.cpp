// `shearfoil schema case|result`: the embedded JSON Schema of a case or of a
// result on stdout.
#include <cstdio>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "contract/assets.hpp"

namespace shearfoil::cli {

int schema_command(const std::vector<std::string>& args) {
  if (args.size() != 1 || (args[0] != "case" && args[0] != "result")) {
    error_line("schema: expected 'case' or 'result' (usage: shearfoil schema case|result)");
    return 2;
  }
  auto text = contract::find_asset("schema/" + args[0] + ".schema.json");
  if (!text) {
    error_line("schema: " + args[0] + " schema not embedded in this build");
    return 1;
  }
  std::fwrite(text->data(), 1, text->size(), stdout);
  if (text->empty() || text->back() != '\n') std::fputc('\n', stdout);
  return 0;
}

}  // namespace shearfoil::cli
