// Runs xfoil in batch (see xfoil_peer.hpp): writes the coordinates and a
// command script to a fresh temporary folder, runs xfoil with the no-trap shim
// preloaded, and parses the polar file's fixed columns after its dashed line.
#include "support/xfoil/xfoil_peer.hpp"

#include <algorithm>
#include <atomic>
#include <functional>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

namespace shearfoil::test {

std::string xfoil_executable() { return SHEARFOIL_XFOIL; }

std::vector<xfoil_point> run_xfoil(const xfoil_request& r) {
  namespace fs = std::filesystem;
  if (std::string(SHEARFOIL_XFOIL).empty()) throw std::runtime_error("xfoil not found at configure time");
  static std::atomic<int> counter{0};
  const fs::path dir = fs::temp_directory_path() /
                       ("shearfoil-xfoil-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  fs::create_directories(dir);
  {
    std::ofstream f(dir / "foil.dat");
    f << "shearfoil\n";
    f.precision(10);
    for (const auto& [x, y] : r.points) f << x << " " << y << "\n";
  }
  {
    std::ofstream s(dir / "in.txt");
    s << "PLOP\nG F\n\n";
    s << "LOAD " << (dir / "foil.dat").string() << "\nPANE\nOPER\n";
    if (r.viscous) {
      s << "VISC " << r.reynolds << "\nVPAR\nN " << r.ncrit << "\n";
      if (r.xtr_top || r.xtr_bot) s << "XTR\n" << r.xtr_top.value_or(1.0) << "\n" << r.xtr_bot.value_or(1.0) << "\n";
      s << "\n";
    }
    s << "ITER 100\nPACC\n" << (dir / "polar.txt").string() << "\n\n";
    // Marching away from zero in both directions (each point starts from the
    // previous one's boundary layer, re-initialised before the negative
    // branch) converges where a single sweep from the lowest angle stalls.
    std::vector<double> up, down;
    for (double a : r.alphas_deg) (a >= 0.0 ? up : down).push_back(a);
    std::sort(up.begin(), up.end());
    std::sort(down.begin(), down.end(), std::greater<>());
    for (double a : up) s << "ALFA " << a << "\n";
    if (!down.empty()) s << "INIT\n";
    for (double a : down) s << "ALFA " << a << "\n";
    s << "PACC\n\nQUIT\n";
  }
  const std::string cmd = "cd '" + dir.string() + "' && LD_PRELOAD='" + SHEARFOIL_NOFPE + "' '" + SHEARFOIL_XFOIL +
                          "' < in.txt > log.txt 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream p(dir / "polar.txt");
  if (rc != 0 || !p) {
    fs::remove_all(dir);
    throw std::runtime_error("xfoil failed (exit " + std::to_string(rc) + ")");
  }
  std::vector<xfoil_point> out;
  std::string line;
  bool table = false;
  while (std::getline(p, line)) {
    if (line.find("------") != std::string::npos) {
      table = true;
      continue;
    }
    if (!table) continue;
    std::istringstream is(line);
    xfoil_point pt;
    if (is >> pt.alpha >> pt.cl >> pt.cd >> pt.cdp >> pt.cm >> pt.xtr_top >> pt.xtr_bot) out.push_back(pt);
  }
  fs::remove_all(dir);
  return out;
}

}  // namespace shearfoil::test
