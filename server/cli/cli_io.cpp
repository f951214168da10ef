// Terminal input and output shared by the subcommands (see cli.hpp).
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "cli/cli.hpp"

namespace shearfoil::cli {
namespace {

constexpr std::size_t max_input_bytes = 16u << 20;  // a case is at most ~400 kB of .dat text

}  // namespace

void error_line(std::string_view text) {
  std::string line = "shearfoil: ";
  for (char c : text) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", u);
      line += buf;
    } else {
      line += c;
    }
  }
  line += '\n';
  std::fwrite(line.data(), 1, line.size(), stderr);
}

bool read_input(const std::string& path, std::string& text, std::string& error) {
  std::FILE* f = path == "-" ? stdin : std::fopen(path.c_str(), "rb");
  if (!f) {
    error = "cannot read " + path + ": " + std::strerror(errno);
    return false;
  }
  char buf[65536];
  bool ok = true;
  while (true) {
    std::size_t n = std::fread(buf, 1, sizeof buf, f);
    text.append(buf, n);
    if (text.size() > max_input_bytes) {
      error = "cannot read " + path + ": larger than " + std::to_string(max_input_bytes >> 20) + " MiB";
      ok = false;
      break;
    }
    if (n < sizeof buf) {
      if (std::ferror(f)) {
        error = "cannot read " + path + ": " + std::strerror(errno);
        ok = false;
      }
      break;
    }
  }
  if (f != stdin) std::fclose(f);
  return ok;
}

void print_json(const nlohmann::json& j, bool pretty) {
  // Invalid UTF-8 cannot reach here (the parser rejects it), but never let a
  // dump throw halfway through the output: replace, do not abort.
  std::string out = pretty ? j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace)
                           : j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  out += '\n';
  std::fwrite(out.data(), 1, out.size(), stdout);
  std::fflush(stdout);
}

}  // namespace shearfoil::cli
