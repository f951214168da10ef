// `shearfoil serve` and `shearfoil worker`: hand the process over to the HTTP service, which is the
// separate executable `shearfoil-serve` installed next to `shearfoil`. Keeping
// cpp-httplib (and, through Debian's build of it, OpenSSL) out of `shearfoil`
// means `shearfoil solve` neither maps nor relocates them at start-up. execv
// keeps the pid, the open descriptors and the signal dispositions, so a
// supervisor (or a test) that started `shearfoil serve` still talks to the
// service process.
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "cli/cli.hpp"

namespace shearfoil::cli {

int serve_command(const std::string& mode, char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) {
    error_line("serve: cannot locate this executable: " + ec.message());
    return 1;
  }
  const std::string service = (self.parent_path() / "shearfoil-serve").string();
  std::vector<char*> args;
  args.push_back(const_cast<char*>(service.c_str()));
  args.push_back(const_cast<char*>(mode.c_str()));
  for (char** a = argv; *a != nullptr; ++a) args.push_back(*a);
  args.push_back(nullptr);
  ::execv(service.c_str(), args.data());
  error_line("serve: cannot run " + service + ": " + std::strerror(errno));
  return 1;
}

}  // namespace shearfoil::cli
