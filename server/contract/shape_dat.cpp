// Selig .dat export of a result's paneled shape (see shape_dat.hpp).
#include "contract/shape_dat.hpp"

#include <cstdio>

namespace shearfoil::contract {

std::optional<std::string> shape_dat(const nlohmann::json& result) {
  if (!result.is_object()) return std::nullopt;
  auto panels = result.find("panels");
  if (panels == result.end() || !panels->is_object()) return std::nullopt;
  auto xs = panels->find("nodes_x"), ys = panels->find("nodes_y");
  if (xs == panels->end() || ys == panels->end() || !xs->is_array() || !ys->is_array()) return std::nullopt;
  if (xs->size() != ys->size() || xs->size() < 3) return std::nullopt;
  for (std::size_t i = 0; i < xs->size(); ++i)
    if (!(*xs)[i].is_number() || !(*ys)[i].is_number()) return std::nullopt;

  std::string name = "airfoil";
  if (auto c = result.find("case"); c != result.end() && c->is_object()) {
    if (auto a = c->find("airfoil"); a != c->end() && a->is_object()) {
      if (auto code = a->find("code"); code != a->end() && code->is_string())
        name = "NACA " + code->get<std::string>();
      else if (auto type = a->find("type"); type != a->end() && type->is_string())
        name = type->get<std::string>();
    }
  }
  std::string text = name + " (" + std::to_string(xs->size() - 1) + " panels, shearfoil)\n";
  char line[64];
  for (std::size_t k = xs->size(); k-- > 0;) {
    std::snprintf(line, sizeof line, "%11.8f %11.8f\n", (*xs)[k].get<double>(), (*ys)[k].get<double>());
    text += line;
  }
  return text;
}

}  // namespace shearfoil::contract
