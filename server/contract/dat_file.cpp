// The .dat airfoil file reader: Selig and Lednicer coordinate files, as the
// "dat" text of a case's coordinates airfoil (see dat_file.hpp). Every
// failure names its line; nothing throws for bad input.
#include "contract/dat_file.hpp"

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>
#include <vector>

#include "contract/detail.hpp"

namespace shearfoil::contract {
namespace {

using detail::printable;

constexpr std::size_t max_dat_points = 5000;

struct text_line {
  int number;
  std::string_view text;  // trimmed
};

std::string_view trim(std::string_view t) {
  auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; };
  while (!t.empty() && is_space(t.front())) t.remove_prefix(1);
  while (!t.empty() && is_space(t.back())) t.remove_suffix(1);
  return t;
}

// Numbers separated by blanks or commas; false if any token is not a number.
bool parse_numbers(std::string_view t, std::vector<double>& out) {
  out.clear();
  std::size_t i = 0;
  auto sep = [](char c) { return c == ' ' || c == '\t' || c == ',' || c == ';'; };
  while (i < t.size()) {
    while (i < t.size() && sep(t[i])) ++i;
    if (i == t.size()) break;
    std::size_t j = i;
    while (j < t.size() && !sep(t[j])) ++j;
    std::string_view token = t.substr(i, j - i);
    if (token.size() > 1 && token[0] == '+') token.remove_prefix(1);
    double v = 0.0;
    auto r = std::from_chars(token.data(), token.data() + token.size(), v);
    if (r.ec != std::errc() || r.ptr != token.data() + token.size()) return false;
    out.push_back(v);
    i = j;
  }
  return true;
}
}  // namespace

dat_airfoil parse_dat(std::string_view text) {
  dat_airfoil r;
  std::vector<text_line> lines;  // significant lines only: not blank, not comments
  int number = 0;
  for (std::size_t start = 0; start <= text.size();) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++number;
    std::string_view t = trim(text.substr(start, end - start));
    if (!t.empty() && t.front() != '#') lines.push_back({number, t});
    start = end + 1;
  }
  auto fail = [&](int line, const std::string& what) {
    r.points.clear();
    r.error = "line " + std::to_string(line) + ": " + what;
    return r;
  };
  if (lines.empty()) {
    r.error = "contains no coordinates";
    return r;
  }

  std::vector<double> nums;
  std::size_t i = 0;
  auto is_pair = [&](const text_line& l) { return parse_numbers(l.text, nums) && nums.size() == 2; };
  if (!is_pair(lines[0])) {
    r.name = std::string(lines[0].text.substr(0, 200));
    i = 1;
  }
  if (i == lines.size()) return fail(lines.back().number, "no coordinates after the name line");

  // Reads one "x y" line into `p`, or explains why it cannot.
  auto read_point = [&](const text_line& l, solver::vec2& p) -> std::string {
    if (!parse_numbers(l.text, nums) || nums.size() != 2)
      return "expected two numbers, found \"" + printable(l.text, 40) + "\"";
    if (!std::isfinite(nums[0]) || !std::isfinite(nums[1])) return "expected two finite numbers";
    p = {nums[0], nums[1]};
    return {};
  };

  const bool counts_line = is_pair(lines[i]) && nums[0] >= 2 && nums[1] >= 2 &&
                           nums[0] == std::floor(nums[0]) && nums[1] == std::floor(nums[1]);
  if (counts_line) {
    r.lednicer = true;
    const int count_line = lines[i].number;
    if (nums[0] > static_cast<double>(max_dat_points) || nums[1] > static_cast<double>(max_dat_points))
      return fail(count_line, "point counts must be at most " + std::to_string(max_dat_points));
    const auto n_upper = static_cast<std::size_t>(nums[0]);
    const auto n_lower = static_cast<std::size_t>(nums[1]);
    ++i;
    std::vector<solver::vec2> upper, lower;
    for (auto* surface : {&upper, &lower}) {
      const std::size_t want = surface == &upper ? n_upper : n_lower;
      const char* name = surface == &upper ? "upper" : "lower";
      while (surface->size() < want) {
        if (i == lines.size())
          return fail(lines.back().number, "file ends after " + std::to_string(surface->size()) + " of the " +
                                               std::to_string(want) + " " + name + "-surface points");
        solver::vec2 p;
        if (auto e = read_point(lines[i], p); !e.empty()) return fail(lines[i].number, e);
        surface->push_back(p);
        ++i;
      }
    }
    if (i < lines.size())
      return fail(lines[i].number, "unexpected line after the " + std::to_string(n_lower) + " lower-surface points");
    // Selig order: upper trailing edge -> leading edge, then lower leading
    // edge -> trailing edge, the shared leading-edge point once.
    r.points.assign(upper.rbegin(), upper.rend());
    std::size_t first = (lower.front().x == upper.front().x && lower.front().y == upper.front().y) ? 1 : 0;
    r.points.insert(r.points.end(), lower.begin() + static_cast<std::ptrdiff_t>(first), lower.end());
    return r;
  }

  for (; i < lines.size(); ++i) {
    if (r.points.size() == max_dat_points)
      return fail(lines[i].number, "more than " + std::to_string(max_dat_points) + " points");
    solver::vec2 p;
    if (auto e = read_point(lines[i], p); !e.empty()) return fail(lines[i].number, e);
    r.points.push_back(p);
  }
  return r;
}

}  // namespace shearfoil::contract
