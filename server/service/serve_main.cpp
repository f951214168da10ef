// The executable `shearfoil-serve`: the HTTP service and the PostgreSQL
// worker, which `shearfoil serve ARGS` and `shearfoil worker ARGS` exec as
// `shearfoil-serve serve ARGS` / `shearfoil-serve worker ARGS` (see
// server/cli/serve_command.cpp); it may also be run directly that way.
#include <cstdio>
#include <exception>
#include <string>

#include "service/service.hpp"

int main(int argc, char** argv) {
  const std::string mode = argc >= 2 ? argv[1] : "";
  if (mode != "serve" && mode != "worker") {
    std::fputs("usage: shearfoil-serve serve|worker [options] (see 'shearfoil serve --help')\n", stderr);
    return 2;
  }
  try {
    return shearfoil::server::run_service(argc - 2, argv + 2, mode == "worker");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shearfoil-serve: internal error: %s\n", e.what());
    return 1;
  }
}
