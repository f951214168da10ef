// `shearfoil serve`: the HTTP job service, run by the executable
// `shearfoil-serve` (serve_main.cpp) with the arguments that follow "serve".
#pragma once

namespace shearfoil::server {

// Runs the service until SIGTERM or SIGINT, then drains (see app.hpp) and
// returns 0. Returns 2 for bad flags or environment, 1 when the service cannot
// start (database unusable or already served by another process, port taken).
// With `worker` true it is `shearfoil worker`: the same without the HTTP side.
int run_service(int argc, char** argv, bool worker = false);

}  // namespace shearfoil::server
