// The executable `shearfoil-serve`: the HTTP service alone. `shearfoil serve
// ARGS` execs it with ARGS (see server/cli/serve_command.cpp); it may also be
// run directly with the same options as `shearfoil serve`.
#include <cstdio>
#include <exception>

#include "service/service.hpp"

int main(int argc, char** argv) {
  try {
    return shearfoil::server::run_service(argc - 1, argv + 1);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shearfoil-serve: internal error: %s\n", e.what());
    return 1;
  }
}
