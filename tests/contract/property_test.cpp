// Property test: 2000 randomly mutated case documents (fixed seed). parse_case
// never throws; every document it rejects gets well-formed errors; every
// document it accepts passes solver::validate() and normalizes to a fixed point.
#include <gtest/gtest.h>

#include <random>

#include "contract/case_json.hpp"
#include "contract/cases.hpp"
#include "contract/schema_check.hpp"

namespace shearfoil::contract_test {
namespace {

class mutator {
 public:
  explicit mutator(std::uint32_t seed) : rng_(seed) {}

  json mutate(json doc) {
    const int n = 1 + pick(3);
    for (int i = 0; i < n; ++i) mutate_once(doc);
    return doc;
  }

 private:
  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }

  // Pointers of every node of the document (the root included).
  static void collect(const json& node, const std::string& at, std::vector<std::string>& out) {
    out.push_back(at);
    if (node.is_object())
      for (auto it = node.begin(); it != node.end(); ++it) collect(*it, at + "/" + escape(it.key()), out);
    else if (node.is_array())
      for (std::size_t i = 0; i < node.size(); ++i) collect(node[i], at + "/" + std::to_string(i), out);
  }
  static std::string escape(const std::string& s) {
    std::string out;
    for (char c : s) out += c == '~' ? "~0" : c == '/' ? "~1" : std::string(1, c);
    return out;
  }

  std::string random_string() {
    static const std::vector<std::string> pool = {
        "", "uniform", "linear_shear", "gaussian", "naca4", "joukowski", "coordinates", "linear", "cosine",
        "sine", "down", "up", "standard_closed", "closed_form", "stagnation_streamline", "2412", "0012",
        "9999", "0000", "2012", "12", "24120", "x", "\xc3\xa9t\xc3\xa9", "line\nbreak", "1 0\n0 0.1\n0 -0.1\n",
        "name\n2. 2.\n0 0\n1 0\n0 0\n1 0\n", "NaN", "1e400"};
    if (pick(4) == 0) {
      std::string s;
      int len = pick(12);
      for (int i = 0; i < len; ++i) s += static_cast<char>(32 + pick(95));
      return s;
    }
    return pool[static_cast<std::size_t>(pick(static_cast<int>(pool.size())))];
  }

  json random_number() {
    static const std::vector<double> special = {0,    -0.0,  0.5,   0.5000001, 1,    1.0001, 2,    3,     4,
                                                5,    20,    21,    41,        100,  101,    321,  322,   999,
                                                1000, 1001,  2000,  2002,      1e4,  10001,  -1,   -0.95, -0.96,
                                                -30,  30,    30.01, 1e6,       -1e6, 1e300,  -1e300, 1e-300};
    switch (pick(4)) {
      case 0: return special[static_cast<std::size_t>(pick(static_cast<int>(special.size())))];
      case 1: return std::uniform_int_distribution<long long>(-5000, 5000)(rng_);
      case 2: return uniform(-2, 2);
      default: return static_cast<std::int64_t>(special[static_cast<std::size_t>(pick(10))]);
    }
  }

  json random_value(int depth = 0) {
    switch (pick(depth > 1 ? 5 : 8)) {
      case 0: return nullptr;
      case 1: return pick(2) == 0;
      case 2:
      case 3: return random_number();
      case 4: return random_string();
      case 5: {
        json a = json::array();
        int n = pick(4);
        for (int i = 0; i < n; ++i) a.push_back(random_value(depth + 1));
        return a;
      }
      case 6: return json::array({random_number(), random_number()});
      default: {
        json o = json::object();
        int n = pick(3);
        for (int i = 0; i < n; ++i) o[random_key()] = random_value(depth + 1);
        return o;
      }
    }
  }

  std::string random_key() {
    static const std::vector<std::string> keys = {
        "type",  "code",      "camber",     "camber_position", "thickness", "trailing_edge", "center",
        "radius", "points",   "dat",        "speed",           "shear",     "amplitude",     "width",
        "direction", "size",  "grid",       "max",             "tolerance", "field",         "panels",
        "upper_panels", "lower_panels", "control_point", "alpha_deg", "draft", "domain", "iteration",
        "reference", "output", "name", "priority", "panles", "sped", "a/b", "~"};
    return keys[static_cast<std::size_t>(pick(static_cast<int>(keys.size())))];
  }

  void mutate_once(json& doc) {
    std::vector<std::string> pointers;
    collect(doc, "", pointers);
    const json::json_pointer at(pointers[static_cast<std::size_t>(pick(static_cast<int>(pointers.size())))]);
    json& node = doc[at];
    switch (pick(6)) {
      case 0:  // drop the field
        if (!at.empty()) {
          json& parent = doc[at.parent_pointer()];
          if (parent.is_object()) parent.erase(at.back());
          else if (parent.is_array() && !parent.empty()) parent.erase(std::stoul(at.back()));
        }
        break;
      case 1:  // change its type
        node = random_value();
        break;
      case 2:  // an out-of-range or boundary number
        if (node.is_number() && pick(2) == 0) node = node.get<double>() * uniform(-10, 10);
        else if (node.is_number() || pick(3) == 0) node = random_number();
        break;
      case 3:  // a random or plausible-but-wrong string
        node = random_string();
        break;
      case 4:  // an extra property
        if (node.is_object()) node[random_key()] = random_value();
        break;
      default:  // scale a number, or swap an array for a longer/shorter one
        if (node.is_number()) node = node.get<double>() * uniform(-3, 3) + (pick(2) ? 1 : 0);
        else if (node.is_array() && !node.empty()) node.push_back(node.front());
        else node = random_value();
        break;
    }
  }

  std::mt19937 rng_;
};

TEST(ParseCaseProperty, MutatedDocumentsNeverCrashAndAcceptedOnesAreSolvable) {
  const auto bases = valid_cases();
  mutator m(20250601u);
  int accepted = 0, rejected = 0;
  for (int i = 0; i < 2000; ++i) {
    const json doc = m.mutate(bases[static_cast<std::size_t>(i) % bases.size()]);
    contract::parsed_case p;
    ASSERT_NO_THROW(p = contract::parse_case(doc)) << doc.dump();
    if (p.errors.empty()) {
      ++accepted;
      ASSERT_TRUE(p.value.has_value()) << doc.dump();
      EXPECT_EQ(solver::validate(*p.value), "") << doc.dump();
      auto again = contract::parse_case(p.normalized);
      EXPECT_TRUE(again.errors.empty()) << p.normalized.dump();
      EXPECT_EQ(again.normalized, p.normalized) << doc.dump();
    } else {
      ++rejected;
      EXPECT_FALSE(p.value.has_value());
      for (const auto& e : p.errors) {
        EXPECT_TRUE(e.pointer.empty() || e.pointer[0] == '/') << e.pointer;
        EXPECT_FALSE(e.message.empty()) << doc.dump();
        EXPECT_EQ(e.message.find('\n'), std::string::npos) << e.message;
        // The pointer names the field or, for a missing one, its parent.
        json::json_pointer ptr(e.pointer);
        bool located = doc.contains(ptr) || ptr.empty() || doc.contains(ptr.parent_pointer());
        EXPECT_TRUE(located) << e.pointer << " in " << doc.dump();
      }
      EXPECT_EQ(contract::summarize(p.errors).find('\n'), std::string::npos);
    }
  }
  // The mutations should exercise both outcomes substantially.
  EXPECT_GT(accepted, 200);
  EXPECT_GT(rejected, 600);
  std::cout << "accepted " << accepted << ", rejected " << rejected << "\n";
}

}  // namespace
}  // namespace shearfoil::contract_test
