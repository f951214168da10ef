// 10 000 randomly mutated case documents (fixed seed) against the real server:
// every invalid one is answered 4xx problem+json naming its fields and creates
// no job, every valid one is accepted (202); the server neither crashes nor
// hangs. The oracle for "valid" is the contract itself (parse_case, with a
// resolver reading the server's store for stored wind fields), so the test
// checks that the HTTP layer is faithful to it, whatever the mutation. The
// same for mutated wind-field documents (parse_windfield) and CSV bodies.
#include <gtest/gtest.h>

#include <random>

#include "contract/case_json.hpp"
#include "contract/wind_field.hpp"
#include "service/stored_wind_fields.hpp"
#include "service_test_support.hpp"

namespace shearfoil::server {
namespace {

using contract::parse_case;
using contract::parse_windfield;
using contract::parsed_case;
using contract::parsed_windfield;
using contract::windfield_from_csv;

using namespace testing;

std::vector<json> seeds() {
  std::vector<json> s;
  s.push_back(uniform_case(4.0));
  s.push_back({{"airfoil", {{"type", "naca4"}, {"camber", 0.04}, {"camber_position", 0.4}, {"thickness", 0.15}}},
               {"onset", {{"type", "linear_shear"}, {"speed", 10.0}, {"shear", 0.5}}},
               {"alpha_deg", -3.5},
               {"panels", 60}});
  s.push_back(gaussian_case(21));
  s.push_back({{"airfoil", {{"type", "joukowski"}, {"center", {-0.05, 0.05}}, {"radius", 0.5}}},
               {"onset", {{"type", "uniform"}, {"speed", 2.0}}},
               {"upper_panels", 29},
               {"lower_panels", 19},
               {"control_point", 0.75},
               {"reference", {{"speed", 3.0}}}});
  s.push_back({{"airfoil",
                {{"type", "coordinates"},
                 {"points", {{1, 0}, {0.75, 0.04}, {0.5, 0.06}, {0.25, 0.05}, {0, 0}, {0.25, -0.05},
                             {0.5, -0.06}, {0.75, -0.04}, {1, 0}}}}},
               {"onset", {{"type", "uniform"}, {"speed", 1.0}}},
               {"panels", 40}});
  s.push_back({{"airfoil", {{"type", "naca4"}, {"code", "0012"}}},
               {"onset", {{"type", "uniform"}, {"speed", 1.0}}},
               {"draft", {{"type", "cosine"}, {"speed", 0.2}, {"direction", "up"}}},
               {"domain", {{"size", 8}, {"grid", 31}}},
               {"iteration", {{"max", 20}, {"tolerance", 1e-3}}},
               {"name", "fuzz seed"},
               {"priority", 3}});
  // Sweeps and wind fields: a polar, a flight through the built-in microburst, a station on a
  // stored field (wf_1, stored by the test before it starts).
  s.push_back({{"airfoil", {{"type", "naca4"}, {"code", "0012"}}},
               {"onset", {{"type", "uniform"}, {"speed", 1.0}}},
               {"sweep", {{"type", "polar"}, {"alpha_deg", {{"from", -4}, {"to", 8}, {"step", 2}}}}}});
  s.push_back({{"airfoil", {{"type", "naca4"}, {"code", "2412"}}},
               {"alpha_deg", 2.0},
               {"onset", {{"type", "wind_field"}, {"field", {{"type", "microburst"}, {"radius", 1200}}},
                          {"units", {{"length", "ft"}, {"speed", "kt"}}}, {"airspeed", 150}}},
               {"sweep", {{"type", "flight"}, {"x", {-1000, 0, 1000}}, {"altitudes", {250, 750}}}}});
  s.push_back({{"airfoil", {{"type", "naca4"}, {"code", "0012"}}},
               {"onset", {{"type", "wind_field"}, {"field", {{"type", "stored"}, {"id", "wf_1"}}},
                          {"station", {{"x", 0}, {"altitude", 60}}}}}});
  return s;
}

// A small stored field for the seeds above and the wind-field fuzz.
json small_field() {
  return {{"name", "fuzz field"}, {"units", {{"length", "m"}, {"speed", "m/s"}}},
          {"x0", -300}, {"z0", 0}, {"dx", 100}, {"dz", 40}, {"nx", 7}, {"nz", 4},
          {"u", std::vector<double>(28, 3.0)}, {"w", std::vector<double>(28, -1.0)}};
}

class mutator {
 public:
  explicit mutator(std::uint32_t seed) : rng_(seed) {}

  int pick(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }

  json random_value() {
    switch (pick(12)) {
      case 0: return nullptr;
      case 1: return pick(2) == 0;
      case 2: return pick(2001) - 1000;
      case 3: return uniform(-1e3, 1e3);
      case 4: return std::vector<double>{-1e308, -1.0, 0.0, 0.5, 0.6, 1.0, 2.0, 3.0, 1e9, 1e308}[pick(10)];
      case 5: return std::string(pick(3) == 0 ? "" : "x");
      case 6: return std::vector<std::string>{"naca4", "joukowski", "coordinates", "uniform", "linear_shear",
                                              "gaussian", "down", "up", "sine", "2412", "stagnation_streamline"}[pick(11)];
      case 7: return json::array();
      case 8: return json::object();
      case 9: return json::array({pick(10), uniform(-1, 1)});
      case 10: return pick(3) * 2 + 4;
      default: return std::string(static_cast<std::size_t>(pick(40)), "azAZ09_-\"\\/ "[pick(12)]);
    }
  }

  // A random location inside the document: a container and a key in it.
  json* random_container(json& doc, std::string& key, std::size_t& index) {
    json* node = &doc;
    for (int depth = 0; depth < 6; ++depth) {
      if (node->is_object() && !node->empty()) {
        auto it = node->begin();
        std::advance(it, pick(static_cast<int>(node->size())));
        if (pick(3) == 0 || !(it->is_object() || it->is_array())) {
          key = it.key();
          return node;
        }
        node = &*it;
      } else if (node->is_array() && !node->empty()) {
        std::size_t i = static_cast<std::size_t>(pick(static_cast<int>(node->size())));
        if (pick(3) == 0 || !((*node)[i].is_object() || (*node)[i].is_array())) {
          index = i;
          key.clear();
          return node;
        }
        node = &(*node)[i];
      } else {
        break;
      }
    }
    key.clear();
    return nullptr;
  }

  void mutate_once(json& doc) {
    std::string key;
    std::size_t index = 0;
    json* parent = random_container(doc, key, index);
    if (!parent) {
      doc = random_value();
      return;
    }
    json& target = parent->is_object() ? (*parent)[key] : (*parent)[index];
    switch (pick(7)) {
      case 0: target = random_value(); break;
      case 1:  // delete
        if (parent->is_object()) parent->erase(key);
        else parent->erase(index);
        break;
      case 2:  // add an unknown or a known-but-misplaced member
        if (parent->is_object())
          (*parent)[std::vector<std::string>{"bogus", "speed", "panels", "type", "shear", "width", "code",
                                             "priority", "grid"}[pick(9)]] = random_value();
        else parent->push_back(random_value());
        break;
      case 3:  // nudge a number
        if (target.is_number()) target = target.get<double>() * uniform(-3, 3);
        else target = random_value();
        break;
      case 4:  // integer edge values
        target = std::vector<int>{-1, 0, 1, 2, 3, 4, 5, 1000, 2000, 2001, 2002, 321, 322}[pick(13)];
        break;
      case 5:  // replace a subtree with another seed's subtree
        target = seeds()[static_cast<std::size_t>(pick(static_cast<int>(seeds().size())))];
        break;
      default:  // swap in a different discriminator
        if (target.is_string()) target = random_value();
        else target = json(std::string("uniform"));
    }
  }

  // Returns the body text and whether it is JSON at all.
  std::string mutate(const json& seed, bool& text_level) {
    json doc = seed;
    int n = 1 + pick(3);
    for (int i = 0; i < n; ++i) mutate_once(doc);
    std::string text = doc.dump();
    text_level = pick(10) == 0;
    if (text_level && !text.empty()) {
      switch (pick(3)) {
        case 0: text.resize(static_cast<std::size_t>(pick(static_cast<int>(text.size())))); break;
        case 1: text[static_cast<std::size_t>(pick(static_cast<int>(text.size())))] = "{}[],:\"\\x\x01\xff"[pick(11)]; break;
        default: text.insert(static_cast<std::size_t>(pick(static_cast<int>(text.size()))), 1, "{[,\"\xc3"[pick(5)]);
      }
    }
    return text;
  }

 private:
  std::mt19937 rng_;
};

TEST(Fuzz, TenThousandMutatedCasesAreAnsweredFaithfully) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto client = s.client();
  client.set_keep_alive(true);
  auto stored = client.Post("/v1/windfields", small_field().dump(), "application/json");
  ASSERT_TRUE(stored);
  ASSERT_EQ(stored->status, 201) << stored->body;
  const auto resolver = store_resolver(s.store());
  mutator m(20261213u);
  const auto base = seeds();
  int valid = 0, invalid = 0, malformed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 10000; ++i) {
    bool text_level = false;
    const std::string body = m.mutate(base[static_cast<std::size_t>(m.pick(static_cast<int>(base.size())))], text_level);

    // The oracle.
    auto doc = json::parse(body, nullptr, false);
    std::optional<parsed_case> expected;
    if (!doc.is_discarded()) expected = parse_case(doc, resolver);

    auto r = client.Post("/v1/jobs", body, "application/json");
    ASSERT_TRUE(r) << "no answer to document " << i << ": " << body;
    if (expected && expected->errors.empty()) {
      ASSERT_EQ(r->status, 202) << "valid document " << i << " refused: " << body << "\n" << r->body;
      ++valid;
      continue;
    }
    ASSERT_GE(r->status, 400) << body;
    ASSERT_LT(r->status, 500) << "document " << i << ": " << body << "\n" << r->body;
    ASSERT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    auto problem = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(problem.is_object()) << r->body;
    ASSERT_EQ(problem["status"], r->status);
    ASSERT_TRUE(problem["errors"].is_array() && !problem["errors"].empty()) << r->body;
    for (auto& e : problem["errors"]) {
      ASSERT_TRUE(e["pointer"].is_string()) << r->body;
      ASSERT_FALSE(e.value("message", "").empty()) << r->body;
    }
    if (!expected) {
      ASSERT_EQ(r->status, 400) << body;
      ++malformed;
      continue;
    }
    ASSERT_EQ(r->status, 422) << body << "\n" << r->body;
    // The same fields the contract names, in the same order.
    std::vector<std::string> got, want;
    for (auto& e : problem["errors"]) got.push_back(e["pointer"]);
    for (auto& e : expected->errors) want.push_back(e.pointer);
    ASSERT_EQ(got, want) << body;
    // A field is named: a pointer into the document, or the document itself
    // when it is not an object at all.
    bool named = !doc.is_object();
    for (auto& p : got) named = named || !p.empty();
    ASSERT_TRUE(named) << body << "\n" << r->body;
    ++invalid;
    (void)text_level;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("fuzz: %d valid, %d invalid, %d malformed in %.1f s\n", valid, invalid, malformed, seconds);
  EXPECT_GT(valid, 100);
  EXPECT_GT(invalid, 3000);
  EXPECT_GT(malformed, 300);
  // Exactly the valid documents became jobs.
  EXPECT_EQ(s.store().counts()[job_status::queued], valid);
  auto h = client.Get("/healthz");
  ASSERT_TRUE(h);
  EXPECT_EQ(h->status, 200);
}

// Mutated wind-field documents (JSON) and CSV bodies: valid ones are stored
// (201), invalid ones answered 422 with the contract's pointers, malformed
// ones 400; never a 5xx, and exactly the valid ones stored.
TEST(Fuzz, MutatedWindFieldsAreAnsweredFaithfully) {
  test_server s([](service_config& c) { c.workers = 0; });
  auto client = s.client();
  client.set_keep_alive(true);
  mutator m(4u);
  const json base = small_field();
  int stored = 0, invalid = 0, malformed = 0;
  for (int i = 0; i < 2000; ++i) {
    bool text_level = false;
    const std::string body = m.mutate(base, text_level);
    auto doc = json::parse(body, nullptr, false);
    std::optional<parsed_windfield> expected;
    if (!doc.is_discarded()) expected = parse_windfield(doc);
    auto r = client.Post("/v1/windfields", body, "application/json");
    ASSERT_TRUE(r) << "no answer to document " << i << ": " << body;
    ASSERT_LT(r->status, 500) << body << "\n" << r->body;
    if (expected && expected->errors.empty()) {
      ASSERT_EQ(r->status, 201) << "valid field " << i << " refused: " << body << "\n" << r->body;
      ++stored;
      continue;
    }
    ASSERT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    auto problem = json::parse(r->body, nullptr, false);
    ASSERT_TRUE(problem.is_object() && problem["errors"].is_array() && !problem["errors"].empty()) << r->body;
    if (!expected) {
      ASSERT_EQ(r->status, 400) << body;
      ++malformed;
      continue;
    }
    ASSERT_EQ(r->status, 422) << body << "\n" << r->body;
    std::vector<std::string> got, want;
    for (auto& e : problem["errors"]) got.push_back(e["pointer"]);
    for (auto& e : expected->errors) want.push_back(e.pointer);
    ASSERT_EQ(got, want) << body;
    ++invalid;
  }
  // CSV: lines dropped, duplicated, fields garbled, bytes flipped.
  std::vector<std::string> lines = {"x,z,u,w"};
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 4; ++k)
      lines.push_back(std::to_string(k * 50) + "," + std::to_string(j * 20) + ",1.5,-0.5");
  int csv_stored = 0, csv_refused = 0;
  for (int i = 0; i < 1000; ++i) {
    auto copy = lines;
    const int edits = m.pick(3);
    for (int e = 0; e < edits; ++e) {
      auto at = static_cast<std::size_t>(m.pick(static_cast<int>(copy.size())));
      switch (m.pick(5)) {
        case 0: copy.erase(copy.begin() + static_cast<long>(at)); break;
        case 1: copy.insert(copy.begin() + static_cast<long>(at), copy[at]); break;
        case 2: copy[at] += ",9"; break;
        case 3: copy[at] = "\"" + copy[at]; break;
        default:
          if (!copy[at].empty())
            copy[at][static_cast<std::size_t>(m.pick(static_cast<int>(copy[at].size())))] = "x,.\"\x01\xff 9e"[m.pick(9)];
      }
      if (copy.empty()) break;
    }
    std::string body;
    for (auto& l : copy) body += l + (m.pick(2) ? "\n" : "\r\n");
    auto r = client.Post("/v1/windfields?length=ft", body, "text/csv");
    ASSERT_TRUE(r) << body;
    ASSERT_LT(r->status, 500) << body << "\n" << r->body;
    if (r->status == 201) {
      ++csv_stored;
      continue;
    }
    ASSERT_TRUE(r->status == 400 || r->status == 422) << r->status << " " << body;
    ASSERT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    // A 422 is exactly what the contract says about the body.
    if (r->status == 422) {
      auto want = windfield_from_csv(body, "ft", "", "");
      ASSERT_FALSE(want.errors.empty()) << body;
      ASSERT_EQ(json::parse(r->body)["errors"][0]["pointer"], want.errors[0].pointer) << body;
    }
    ++csv_refused;
  }
  std::printf("windfield fuzz: JSON %d stored, %d invalid, %d malformed; CSV %d stored, %d refused\n", stored,
              invalid, malformed, csv_stored, csv_refused);
  EXPECT_GT(stored, 50);
  EXPECT_GT(invalid, 500);
  EXPECT_GT(csv_stored, 50);
  EXPECT_GT(csv_refused, 200);
  EXPECT_EQ(json::parse(client.Get("/v1/windfields?limit=1")->body)["total"], stored + csv_stored);
}

}  // namespace
}  // namespace shearfoil::server
