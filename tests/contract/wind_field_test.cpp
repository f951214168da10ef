// Wind-field documents: parse_windfield (the JSON body of POST /v1/windfields)
// and windfield_from_csv (the CSV upload), with errors that name the field or
// the CSV line, and no crash on any input.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "contract/cases.hpp"
#include "contract/schema_check.hpp"
#include "contract/wind_field.hpp"

namespace shearfoil::contract_test {
namespace {

using json = nlohmann::json;
using contract::field_error;
using contract::parse_windfield;
using contract::windfield_from_csv;
using ::testing::HasSubstr;

// A 3 x 2 grid with u = 10 x + z, w = -z (x fastest).
json small_document() {
  return json::parse(R"({"name": "small", "units": {"length": "ft", "speed": "kt"},
    "x0": -100, "z0": 0, "dx": 50, "dz": 25, "nx": 3, "nz": 2,
    "u": [-1000, -500, 0, -975, -475, 25], "w": [0, 0, 0, -25, -25, -25]})");
}

// The same grid as CSV, one line per node, in the given node order.
std::string small_csv(const std::vector<int>& order, const std::string& header = "x,z,u,w") {
  std::string out = "# a comment\n" + header + "\n";
  for (int k : order) {
    const int i = k % 3, j = k / 3;
    const double x = -100 + 50 * i, z = 25 * j;
    char line[128];
    std::snprintf(line, sizeof line, "%g,%g,%g,%g\n", x, z, 10 * x + z, -z);
    out += line;
  }
  return out;
}

// ---------------------------------------------------------------- JSON

TEST(WindfieldJson, AcceptsAndNormalizes) {
  auto p = parse_windfield(small_document());
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  EXPECT_EQ(p.normalized["name"], "small");
  EXPECT_EQ(p.normalized["units"], json::parse(R"({"length": "ft", "speed": "kt"})"));
  EXPECT_EQ(p.normalized["nx"], 3);
  EXPECT_EQ(p.normalized["u"][5], 25.0);
  // Defaults: no name, SI units.
  json bare = small_document();
  bare.erase("name");
  bare.erase("units");
  p = parse_windfield(bare);
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  EXPECT_EQ(p.normalized["name"], "");
  EXPECT_EQ(p.normalized["units"], json::parse(R"({"length": "m", "speed": "m/s"})"));
  // A normalized document is accepted again unchanged, and what GET adds is dropped.
  json got = p.normalized;
  got["id"] = "wf_1";
  got["created_at"] = "2024-01-01T00:00:00Z";
  got["links"] = {{"self", "/v1/windfields/wf_1"}};
  got["x_max"] = 0;
  auto again = parse_windfield(got);
  ASSERT_TRUE(again.errors.empty()) << describe(again.errors);
  EXPECT_EQ(again.normalized, p.normalized);
}

TEST(WindfieldJson, ConvertsToSi) {
  auto p = parse_windfield(small_document());
  ASSERT_TRUE(p.errors.empty());
  const solver::gridded_wind g = contract::gridded_wind_from_document(p.normalized);
  EXPECT_DOUBLE_EQ(g.x0, -100 * 0.3048);
  EXPECT_DOUBLE_EQ(g.dz, 25 * 0.3048);
  EXPECT_DOUBLE_EQ(g.u[5], 25 * 1852.0 / 3600.0);
  EXPECT_DOUBLE_EQ(g.w[3], -25 * 1852.0 / 3600.0);
  EXPECT_TRUE(g.validate().empty()) << g.validate();
}

TEST(WindfieldJson, ErrorsNameTheField) {
  auto with = [](const json& patch) {
    json d = small_document();
    d.merge_patch(patch);
    return parse_windfield(d).errors;
  };
  expect_one_error(with({{"u", {1, 2, 3, 4, 5}}}), "/u", "expected 6 values (nx*nz), found 5");
  expect_one_error(with({{"w", {1, 2, 3, 4, 5, 6, 7}}}), "/w", "expected 6 values (nx*nz), found 7");
  expect_one_error(with({{"u", {1, 2, "x", 4, 5, 6}}}), "/u/2", "finite number");
  expect_one_error(with({{"u", {1, 2, 3, 4, 5, 1e300}}}), "/u/5", "between -10000 and 10000");
  expect_one_error(with({{"u", "many"}}), "/u", "must be an array");
  expect_one_error(with({{"nx", 1}}), "/nx", "between 2 and 100000");
  expect_one_error(with({{"nz", 2.5}}), "/nz", "integer");
  expect_one_error(with({{"nx", true}}), "/nx", "integer");
  expect_one_error(with({{"dx", 0}}), "/dx", "> 0");
  expect_one_error(with({{"dz", -1}}), "/dz", "> 0");
  expect_one_error(with({{"x0", "left"}}), "/x0", "number");
  expect_one_error(with({{"x0", nullptr}}), "/x0", "is required");
  expect_one_error(with({{"units", {{"speed", "mph"}}}}), "/units/speed", "m/s, ft/s or kt");
  expect_one_error(with({{"units", {{"length", "km"}}}}), "/units/length", "m or ft");
  expect_one_error(with({{"units", {{"lenght", "m"}}}}), "/units/lenght", "unknown property");
  expect_one_error(with({{"colour", "red"}}), "/colour", "unknown property");
  expect_one_error(with({{"name", 7}}), "/name", "string");
  expect_one_error(with({{"name", std::string(201, 'a')}}), "/name", "200");
  // Too many nodes: the count is refused before the arrays are looked at.
  expect_one_error(with({{"nx", 1000}, {"nz", 1000}}), "/nx", "at most 250000 (is 1000000)");
  json zeros = json::array();
  for (int k = 0; k < 24; ++k) zeros.push_back(0);
  expect_one_error(with({{"dx", 9.9e6}, {"nx", 12}, {"x0", 1e7}, {"u", zeros}, {"w", zeros}}), "/dx", "within 1e8");
  // 49.0 counts as an integer (as in JSON Schema).
  EXPECT_TRUE(with({{"nx", 3.0}}).empty());
}

TEST(WindfieldJson, NotAnObject) {
  for (const json& j : {json(nullptr), json(3), json("grid"), json::array()})
    expect_one_error(parse_windfield(j).errors, "", "must be an object");
  // An empty object: every required member named once.
  auto e = parse_windfield(json::object()).errors;
  EXPECT_EQ(e.size(), 8u) << describe(e);
}

// ---------------------------------------------------------------- CSV

TEST(WindfieldCsv, GoodFileGivesTheSameDocumentAsJson) {
  auto p = windfield_from_csv(small_csv({0, 1, 2, 3, 4, 5}), "ft", "kt", "small");
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  EXPECT_EQ(p.normalized, parse_windfield(small_document()).normalized);
}

// A "# units:" comment (what `shearfoil windfield --csv` writes) states the
// file's units: it applies when the request names none, agrees silently,
// and a request naming another unit is refused at that unit's pointer.
TEST(WindfieldCsv, AUnitsCommentIsHonouredOrContradictionRefused) {
  const std::string body = "# units: length ft, speed kt; u along +x, w upward\n" + small_csv({0, 1, 2, 3, 4, 5});
  const json expected = parse_windfield(small_document()).normalized;
  auto p = windfield_from_csv(body, "", "", "small");
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  EXPECT_EQ(p.normalized, expected);  // ft and kt, from the comment
  p = windfield_from_csv(body, "ft", "kt", "small");
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  EXPECT_EQ(p.normalized, expected);

  p = windfield_from_csv(body, "m", "", "small");
  ASSERT_EQ(p.errors.size(), 1u) << describe(p.errors);
  EXPECT_EQ(p.errors[0].pointer, "/units/length");
  EXPECT_THAT(p.errors[0].message, HasSubstr("length=m"));
  EXPECT_THAT(p.errors[0].message, HasSubstr("says length ft"));
  p = windfield_from_csv(body, "ft", "m/s", "small");
  ASSERT_EQ(p.errors.size(), 1u) << describe(p.errors);
  EXPECT_EQ(p.errors[0].pointer, "/units/speed");

  // Case and spacing do not matter; only the units it names.
  p = windfield_from_csv("#Units: Length ft\n" + small_csv({0, 1, 2, 3, 4, 5}), "", "", "");
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  EXPECT_EQ(p.normalized["units"], (json{{"length", "ft"}, {"speed", "m/s"}}));

  // Without a comment or parameters: m and m/s, the default of every document.
  p = windfield_from_csv(small_csv({0, 1, 2, 3, 4, 5}), "", "", "");
  ASSERT_TRUE(p.errors.empty()) << describe(p.errors);
  EXPECT_EQ(p.normalized["units"], (json{{"length", "m"}, {"speed", "m/s"}}));

  // A comment that names no known unit, or two comments, point at their line.
  p = windfield_from_csv("# units: length furlongs\n" + small_csv({0, 1, 2, 3, 4, 5}), "", "", "");
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].pointer, "/csv/line/1");
  EXPECT_THAT(p.errors[0].message, HasSubstr("furlongs"));
  p = windfield_from_csv("# units: length ft\n# units: length m\n" + small_csv({0, 1, 2, 3, 4, 5}), "", "", "");
  ASSERT_EQ(p.errors.size(), 1u);
  EXPECT_EQ(p.errors[0].pointer, "/csv/line/2");
}

TEST(WindfieldCsv, RowsInAnyOrderAndColumnsInAnyOrder) {
  const auto reference = windfield_from_csv(small_csv({0, 1, 2, 3, 4, 5}), "ft", "kt", "small").normalized;
  auto permuted = windfield_from_csv(small_csv({5, 3, 1, 0, 4, 2}), "ft", "kt", "small");
  ASSERT_TRUE(permuted.errors.empty()) << describe(permuted.errors);
  EXPECT_EQ(permuted.normalized, reference);
  // Columns reordered, names in another case and quoted, CRLF line ends, a BOM.
  std::string text = "\xEF\xBB\xBF\"W\",U,Z,X\r\n";
  for (int k : {4, 0, 2, 1, 5, 3}) {
    const int i = k % 3, j = k / 3;
    const double x = -100 + 50 * i, z = 25 * j;
    text += std::to_string(-z) + ", " + std::to_string(10 * x + z) + "," + std::to_string(z) + "," +
            std::to_string(x) + "\r\n";
  }
  auto shuffled = windfield_from_csv(text, "ft", "kt", "small");
  ASSERT_TRUE(shuffled.errors.empty()) << describe(shuffled.errors);
  EXPECT_EQ(shuffled.normalized["u"], reference["u"]);
  EXPECT_EQ(shuffled.normalized["w"], reference["w"]);
  EXPECT_EQ(shuffled.normalized["dx"], 50.0);
  // Default units.
  auto si = windfield_from_csv(small_csv({0, 1, 2, 3, 4, 5}), "", "", "");
  ASSERT_TRUE(si.errors.empty());
  EXPECT_EQ(si.normalized["units"], json::parse(R"({"length": "m", "speed": "m/s"})"));
}

TEST(WindfieldCsv, MissingNode) {
  // Node 4 (x = -50, z = 25) left out: the line count and the grid disagree.
  auto e = windfield_from_csv(small_csv({0, 1, 2, 3, 5}), "m", "m/s", "").errors;
  expect_one_error(e, "/csv", "no node at x = -50, z = 25");
  EXPECT_THAT(e[0].message, HasSubstr("3 x 2 grid"));
  // The last node missing too.
  expect_one_error(windfield_from_csv(small_csv({0, 1, 2, 3, 4}), "m", "m/s", "").errors, "/csv",
                   "no node at x = 0, z = 25");
}

TEST(WindfieldCsv, DuplicateNode) {
  // Line 1 is the comment, 2 the header, 3.. the nodes: node 1 again on line 9.
  auto e = windfield_from_csv(small_csv({0, 1, 2, 3, 4, 5, 1}), "m", "m/s", "").errors;
  expect_one_error(e, "/csv/line/9", "duplicate node x = -50, z = 0 (first at line 4)");
  EXPECT_THAT(e[0].message, ::testing::StartsWith("line 9: "));
}

TEST(WindfieldCsv, IrregularSpacing) {
  // x values -100, -50, 10: not equally spaced; the offending value's line is named.
  std::string text = "x,z,u,w\n";
  for (double z : {0.0, 25.0})
    for (double x : {-100.0, -50.0, 10.0}) text += std::to_string(x) + "," + std::to_string(z) + ",1,0\n";
  auto e = windfield_from_csv(text, "m", "m/s", "").errors;
  expect_one_error(e, "/csv/line/3", "x = -50 breaks the regular spacing");
  EXPECT_THAT(e[0].message, HasSubstr("spacing of 55"));
  // A whole column missing is irregular too: x = -100, -50, 50 (0 absent).
  text = "x,z,u,w\n";
  for (double z : {0.0, 25.0})
    for (double x : {-100.0, -50.0, 50.0}) text += std::to_string(x) + "," + std::to_string(z) + ",1,0\n";
  e = windfield_from_csv(text, "m", "m/s", "").errors;
  ASSERT_EQ(e.size(), 1u);
  EXPECT_THAT(e[0].message, HasSubstr("breaks the regular spacing"));
  // Within 1e-6 of the spacing is regular (a generator's rounding).
  text = "x,z,u,w\n0,0,1,0\n1.0000000001,0,1,0\n2,0,1,0\n0,1,1,0\n1.0000000001,1,1,0\n2,1,1,0\n";
  EXPECT_TRUE(windfield_from_csv(text, "m", "m/s", "").errors.empty());
}

TEST(WindfieldCsv, TooFewDistinctValues) {
  expect_one_error(windfield_from_csv("x,z,u,w\n0,0,1,0\n0,1,1,0\n", "m", "m/s", "").errors, "/csv",
                   "needs at least 2 distinct x values (found 1: 0)");
  expect_one_error(windfield_from_csv("x,z,u,w\n0,5,1,0\n1,5,1,0\n", "m", "m/s", "").errors, "/csv",
                   "needs at least 2 distinct z values");
}

TEST(WindfieldCsv, NonFiniteAndGarbage) {
  expect_one_error(windfield_from_csv("x,z,u,w\n0,0,nan,0\n", "m", "m/s", "").errors, "/csv/line/2",
                   "u is not a finite number");
  expect_one_error(windfield_from_csv("x,z,u,w\n0,0,1,inf\n", "m", "m/s", "").errors, "/csv/line/2",
                   "w is not a finite number");
  expect_one_error(windfield_from_csv("x,z,u,w\n0,0,1,0\n1,0,abc,0\n", "m", "m/s", "").errors, "/csv/line/3",
                   "u: expected a number, found \"abc\"");
  expect_one_error(windfield_from_csv("x,z,u,w\n0,0,1\n", "m", "m/s", "").errors, "/csv/line/2",
                   "expected 4 comma-separated values, found 3");
  expect_one_error(windfield_from_csv("x,z,u,w\n1e9,0,1,0\n", "m", "m/s", "").errors, "/csv/line/2",
                   "out of range");
  expect_one_error(windfield_from_csv("0,0,1,0\n1,0,1,0\n", "m", "m/s", "").errors, "/csv/line/1",
                   "expected a header naming the columns x, z, u, w");
  expect_one_error(windfield_from_csv("x,z,u,v\n", "m", "m/s", "").errors, "/csv/line/1", "unknown column 'v'");
  expect_one_error(windfield_from_csv("x,z,u\n", "m", "m/s", "").errors, "/csv/line/1", "no column 'w'");
  expect_one_error(windfield_from_csv("x,x,z,u,w\n", "m", "m/s", "").errors, "/csv/line/1", "'x' appears twice");
  expect_one_error(windfield_from_csv("x,z,u,w\n", "m", "m/s", "").errors, "/csv", "no data lines");
  expect_one_error(windfield_from_csv("", "m", "m/s", "").errors, "/csv", "no header line");
  expect_one_error(windfield_from_csv("# only a comment\n\n", "m", "m/s", "").errors, "/csv", "no header line");
  expect_one_error(windfield_from_csv(std::string("x,z,u,w\n0,0\0,1,0\n", 17), "m", "m/s", "").errors,
                   "/csv/line/2", "NUL");
  expect_one_error(windfield_from_csv(small_csv({0, 1, 2, 3, 4, 5}), "km", "m/s", "").errors, "/units/length",
                   "m or ft");
  expect_one_error(windfield_from_csv(small_csv({0, 1, 2, 3, 4, 5}), "m", "mph", "").errors, "/units/speed",
                   "m/s, ft/s or kt");
}

TEST(WindfieldCsv, HugeCounts) {
  // 250001 nodes: refused at the line that passes the limit.
  std::string text = "x,z,u,w\n";
  text.reserve(250002 * 12);
  for (int k = 0; k <= 250000; ++k) text += std::to_string(k % 500) + "," + std::to_string(k / 500) + ",0,0\n";
  auto e = windfield_from_csv(text, "m", "m/s", "").errors;
  expect_one_error(e, "/csv/line/250002", "more than 250000 nodes");
  // 200000 distinct x values and 2 distinct z in 200001 lines: the grid would
  // be 400000 nodes; found missing without allocating it.
  text = "x,z,u,w\n";
  for (int k = 0; k < 200000; ++k) text += std::to_string(k) + ",0,0,0\n";
  text += "0,1,0,0\n";
  e = windfield_from_csv(text, "m", "m/s", "").errors;
  expect_one_error(e, "/csv", "at most 100000 distinct values per axis");
  text = "x,z,u,w\n";
  for (int k = 0; k < 50000; ++k) text += std::to_string(k) + ",0,0,0\n";
  text += "0,1,0,0\n";
  expect_one_error(windfield_from_csv(text, "m", "m/s", "").errors, "/csv", "no node at x = 1, z = 1");
}

// Random bytes and mutated files: never a crash, and either errors or a valid document.
TEST(WindfieldCsv, NeverCrashes) {
  std::mt19937 rng(7);
  const std::string good = small_csv({0, 1, 2, 3, 4, 5});
  const std::string alphabet = "0123456789,.-+eE\n\r #xzuwXZUWnaif\"";
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = good;
    const int edits = 1 + static_cast<int>(rng() % 6);
    for (int k = 0; k < edits && !text.empty(); ++k) {
      const std::size_t at = rng() % text.size();
      switch (rng() % 3) {
        case 0: text[at] = alphabet[rng() % alphabet.size()]; break;
        case 1: text.erase(at, 1); break;
        default: text.insert(at, 1, static_cast<char>(rng() % 256)); break;
      }
    }
    auto p = windfield_from_csv(text, "m", "m/s", "");
    if (p.errors.empty()) {
      auto again = parse_windfield(p.normalized);
      EXPECT_TRUE(again.errors.empty()) << describe(again.errors);
    } else {
      EXPECT_TRUE(p.normalized.is_null());
    }
  }
  for (int trial = 0; trial < 200; ++trial) {
    std::string text(rng() % 400, '\0');
    for (char& c : text) c = static_cast<char>(rng() % 256);
    EXPECT_FALSE(windfield_from_csv(text, "m", "m/s", "").errors.empty());
  }
}

}  // namespace
}  // namespace shearfoil::contract_test
