// The case/result contract: JSON Schema validation (valijson), the checks the
// schema cannot express, conversion of a case to solver::solve_case with every
// default filled in, the .dat file reader, and the result document.
//
// This is the only translation unit that includes valijson (it compiles
// slowly). The schemas are the embedded assets schema/case.schema.json and
// schema/result.schema.json, parsed once per process into immutable objects
// (function-local statics, so first use from several threads is safe); each
// validation builds its own valijson::Validator, whose regex cache is the
// only mutable state.
//
// Error reporting. valijson reports a flat list of errors, each with a context
// ("<root>", "[airfoil]", "[points]", "[3]") and a generic description, and for
// a failed oneOf it reports the errors of *every* branch. We turn that into
// one field_error per failing leaf:
//   - the context becomes a JSON pointer ("/airfoil/points/3");
//   - the rule is written from the schema node at that pointer, so it states
//     the whole rule ("must be an even integer between 4 and 2000") rather
//     than the one comparison that failed;
//   - a failed oneOf is narrowed to the branch the user meant: first by JSON
//     type, then by the "type" discriminator, then (for naca4 by code or by
//     parameters, coordinates as points or as a .dat text) by which branch
//     fits the properties the user wrote; that branch alone is validated
//     again (each oneOf branch is also parsed as a schema of its own) and its
//     errors reported, so the user sees "/onset/speed: must be > 0 and ≤
//     10000", not "no oneOf branch matched".
#define VALIJSON_USE_EXCEPTIONS 1

// GCC 12 reports a false -Wrestrict inside libstdc++'s string code as inlined
// into valijson's JSON-pointer helpers (GCC bug 105329); not ours to fix.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wrestrict"
#endif

#include "contract/case_json.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <valijson/adapters/nlohmann_json_adapter.hpp>
#include <valijson/schema.hpp>
#include <valijson/schema_parser.hpp>
#include <valijson/validation_results.hpp>
#include <valijson/validator.hpp>

#include "contract/assets.hpp"

#ifndef SHEARFOIL_VERSION
#define SHEARFOIL_VERSION "0.0.0-unknown"
#endif

namespace shearfoil::server {
namespace {

using json = nlohmann::json;
using tokens = std::vector<std::string>;

constexpr std::size_t max_errors = 100;     // per document; the rest are dropped
constexpr std::size_t max_dat_points = 5000;
constexpr double max_coordinate = 1e6;      // as in the schema's "point"

// ---------------------------------------------------------------- text helpers

// RFC 6901 escaping of one reference token.
std::string escape_token(std::string_view t) {
  std::string out;
  for (char c : t) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

std::string to_pointer(const tokens& path) {
  std::string out;
  for (const auto& t : path) {
    out += '/';
    out += escape_token(t);
  }
  return out;
}

// A user-supplied string made safe for a one-line message: control characters
// escaped, cut to `limit` bytes at a UTF-8 boundary.
std::string printable(std::string_view s, std::size_t limit = 60) {
  bool cut = false;
  if (s.size() > limit) {
    std::size_t n = limit;
    while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
    s = s.substr(0, n);
    cut = true;
  }
  std::string out;
  for (char c : s) {
    auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      out += buf;
    } else {
      out += c;
    }
  }
  if (cut) out += "…";
  return out;
}

std::string single_quoted(std::string_view s) { return "'" + printable(s) + "'"; }

// Shortest decimal that round-trips, without an exponent for ordinary
// magnitudes: 0.0001, 10000, -0.95 (1e-09 and 1e+20 for extreme ones).
std::string number_text(double v) {
  char buf[64];
  const bool ordinary = v == 0.0 || (std::abs(v) >= 1e-4 && std::abs(v) < 1e15);
  auto r = ordinary ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed)
                    : std::to_chars(buf, buf + sizeof buf, v);
  if (r.ec != std::errc()) return std::to_string(v);
  return std::string(buf, r.ptr);
}

std::string value_text(const json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return number_text(v.get<double>());
  return v.dump();
}

std::string join(const std::vector<std::string>& items, std::string_view sep,
                 std::string_view last_sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += (i + 1 == items.size()) ? last_sep : sep;
    out += items[i];
  }
  return out;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// ---------------------------------------------------------------- schemas

// A schema node with its $ref chain followed, and its JSON pointer in the
// schema document (after the last $ref).
struct schema_ref {
  const json* node = nullptr;
  std::string pointer;
};

// One schema document, parsed once: the JSON (for writing rules and filling
// defaults), the valijson schema of the whole document, and a valijson schema
// for every oneOf branch, keyed by the branch's pointer. Branch schemas are
// only needed to explain an error, and building them all costs ~5 ms (each
// wraps the whole document), so they are built on first use, under a lock.
class schema_set {
 public:
  explicit schema_set(std::string_view asset_path) {
    auto text = find_asset(asset_path);
    if (!text) throw std::runtime_error("embedded schema not found: " + std::string(asset_path));
    doc_ = json::parse(*text);  // a build bug if this throws
    populate(doc_, root_);
    collect_branches(doc_, "");
  }
  schema_set(const schema_set&) = delete;
  schema_set& operator=(const schema_set&) = delete;

  const json& doc() const { return doc_; }
  const valijson::Schema& root() const { return root_; }
  const valijson::Schema* branch(const std::string& pointer) const {
    if (!branch_pointers_.count(pointer)) return nullptr;
    std::lock_guard lock(branch_mutex_);
    auto it = branches_.find(pointer);
    if (it != branches_.end()) return it->second.get();
    json wrapper = {{"definitions", doc_.value("definitions", json::object())},
                    {"allOf", json::array({{{"$ref", "#/x-document" + pointer}}})},
                    {"x-document", doc_}};
    auto schema = std::make_unique<valijson::Schema>();
    populate(wrapper, *schema);
    return branches_.emplace(pointer, std::move(schema)).first->second.get();
  }

  // Follows $ref (local "#/..." references only) from `node` at `pointer`.
  schema_ref resolve(const json& node, std::string pointer) const {
    const json* n = &node;
    for (int hops = 0; hops < 32 && n->is_object(); ++hops) {
      auto it = n->find("$ref");
      if (it == n->end() || !it->is_string()) break;
      std::string ref = it->get<std::string>();
      if (ref.empty() || ref[0] != '#') break;
      pointer = ref.substr(1);
      n = &doc_.at(json::json_pointer(pointer));
    }
    return {n, pointer};
  }

  schema_ref root_ref() const { return resolve(doc_, ""); }

 private:
  static void populate(const json& document, valijson::Schema& schema) {
    valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
    valijson::adapters::NlohmannJsonAdapter adapter(document);
    parser.populateSchema(adapter, schema);
  }

  // Every oneOf branch becomes a schema of its own (on first use, in branch()):
  // a wrapper document that carries the whole schema (so that
  // "#/definitions/..." references resolve) and refers to the branch. Here the
  // branches' pointers are only collected.
  void collect_branches(const json& node, const std::string& pointer) {
    if (node.is_object()) {
      for (auto it = node.begin(); it != node.end(); ++it) {
        const std::string& key = it.key();
        if (key == "default" || key == "examples" || key == "const" || key == "enum") continue;
        std::string child = pointer + "/" + escape_token(key);
        if (key == "oneOf" && it->is_array()) {
          for (std::size_t i = 0; i < it->size(); ++i) branch_pointers_.insert(child + "/" + std::to_string(i));
        }
        collect_branches(*it, child);
      }
    } else if (node.is_array()) {
      for (std::size_t i = 0; i < node.size(); ++i)
        collect_branches(node[i], pointer + "/" + std::to_string(i));
    }
  }

  json doc_;
  valijson::Schema root_;
  std::set<std::string> branch_pointers_;
  mutable std::mutex branch_mutex_;
  mutable std::map<std::string, std::unique_ptr<valijson::Schema>> branches_;
};

// The parsed schemas, by asset path; entries are created once and never
// removed, so references stay valid.
const schema_set& schemas(std::string_view asset_path) {
  static std::mutex mutex;
  static std::map<std::string, std::unique_ptr<schema_set>, std::less<>> cache;
  std::lock_guard lock(mutex);
  auto it = cache.find(asset_path);
  if (it == cache.end())
    it = cache.emplace(std::string(asset_path), std::make_unique<schema_set>(asset_path)).first;
  return *it->second;
}

const schema_set& case_schemas() {
  static const schema_set& s = schemas("schema/case.schema.json");
  return s;
}

bool validates(const valijson::Schema& schema, const json& value) {
  valijson::Validator validator;
  valijson::adapters::NlohmannJsonAdapter target(value);
  return validator.validate(schema, target, nullptr);
}

// ---------------------------------------------------------------- rules

bool has_type(const json& node, std::string_view type) {
  auto it = node.find("type");
  return it != node.end() && it->is_string() && it->get<std::string>() == type;
}

// Whether `value` has the JSON type a schema node asks for (const, enum and
// type are looked at; a node without them accepts anything).
bool type_compatible(const json& node, const json& value) {
  auto same_kind = [](const json& a, const json& b) {
    if (a.is_number() && b.is_number()) return true;
    return a.type() == b.type();
  };
  if (auto it = node.find("const"); it != node.end()) return same_kind(*it, value);
  if (auto it = node.find("enum"); it != node.end() && it->is_array()) {
    return std::any_of(it->begin(), it->end(), [&](const json& e) { return same_kind(e, value); });
  }
  auto it = node.find("type");
  if (it == node.end() || !it->is_string()) return true;
  const std::string t = it->get<std::string>();
  if (t == "object") return value.is_object();
  if (t == "array") return value.is_array();
  if (t == "string") return value.is_string();
  if (t == "number") return value.is_number();
  if (t == "integer") return value.is_number_integer();
  if (t == "boolean") return value.is_boolean();
  if (t == "null") return value.is_null();
  return true;
}

// "between 4 and 2000", "> 0 and ≤ 10000", "≥ 0"; empty without bounds.
std::string range_text(const json& node) {
  auto get = [&](const char* key) -> const json* {
    auto it = node.find(key);
    return (it != node.end() && it->is_number()) ? &*it : nullptr;
  };
  const json* min = get("minimum");
  const json* xmin = get("exclusiveMinimum");
  const json* max = get("maximum");
  const json* xmax = get("exclusiveMaximum");
  if (min && max && !xmin && !xmax) return "between " + value_text(*min) + " and " + value_text(*max);
  std::vector<std::string> parts;
  if (xmin) parts.push_back("> " + value_text(*xmin));
  else if (min) parts.push_back("≥ " + value_text(*min));
  if (xmax) parts.push_back("< " + value_text(*xmax));
  else if (max) parts.push_back("≤ " + value_text(*max));
  return join(parts, " and ", " and ");
}

std::string plural_noun(const schema_set& s, const json& array_node) {
  auto it = array_node.find("items");
  if (it == array_node.end() || !it->is_object()) return "items";
  const json& items = *s.resolve(*it, "").node;
  if (auto t = items.find("title"); t != items.end() && t->is_string()) return t->get<std::string>() + "s";
  if (has_type(items, "number")) return "numbers";
  if (has_type(items, "integer")) return "integers";
  if (has_type(items, "string")) return "strings";
  if (has_type(items, "object")) return "objects";
  if (has_type(items, "array")) return "arrays";
  return "items";
}

// The whole rule of a schema node, in words: what the user must write there.
std::string rule_text(const schema_set& s, const json& node, const json* value) {
  if (auto it = node.find("enum"); it != node.end() && it->is_array()) {
    std::vector<std::string> items;
    for (const auto& e : *it) items.push_back(value_text(e));
    return "must be one of " + join(items, ", ", ", ");
  }
  if (auto it = node.find("const"); it != node.end()) return "must be " + it->dump();
  if (has_type(node, "integer") || has_type(node, "number")) {
    std::string what;
    if (has_type(node, "integer")) {
      what = "an integer";
      if (auto m = node.find("multipleOf"); m != node.end() && m->is_number()) {
        what = m->get<double>() == 2.0 ? "an even integer" : "an integer multiple of " + value_text(*m);
      }
    } else if (!value || !value->is_number()) {
      what = "a number";
    }
    std::string range = range_text(node);
    if (what.empty() && range.empty()) what = "a number";
    return "must be " + what + (what.empty() || range.empty() ? "" : " ") + range;
  }
  if (has_type(node, "string")) {
    std::string out = "must be a";
    auto min = node.find("minLength");
    auto max = node.find("maxLength");
    bool non_empty = min != node.end() && min->is_number() && min->get<double>() >= 1;
    out += non_empty ? " non-empty string" : " string";
    if (auto p = node.find("pattern"); p != node.end() && p->is_string())
      out += " matching " + p->get<std::string>();
    if (max != node.end() && max->is_number()) out += " of at most " + value_text(*max) + " characters";
    if (auto e = node.find("examples"); e != node.end() && e->is_array() && !e->empty())
      out += ", such as " + (*e)[0].dump();
    return out;
  }
  if (has_type(node, "array")) {
    auto min = node.find("minItems");
    auto max = node.find("maxItems");
    bool has_min = min != node.end() && min->is_number();
    bool has_max = max != node.end() && max->is_number();
    std::string count;
    if (has_min && has_max && *min == *max) count = value_text(*min) + " ";
    else if (has_min && has_max) count = value_text(*min) + " to " + value_text(*max) + " ";
    else if (has_min) count = "at least " + value_text(*min) + " ";
    else if (has_max) count = "at most " + value_text(*max) + " ";
    return "must be an array of " + count + plural_noun(s, node);
  }
  if (has_type(node, "object")) return "must be an object";
  if (has_type(node, "boolean")) return "must be true or false";
  return {};
}

// A short name for one oneOf alternative: "\"stagnation_streamline\"",
// "an object with 'speed'".
std::string alternative_text(const json& branch) {
  if (auto it = branch.find("const"); it != branch.end()) return it->dump();
  if (has_type(branch, "object")) {
    std::vector<std::string> req;
    if (auto r = branch.find("required"); r != branch.end() && r->is_array())
      for (const auto& k : *r)
        if (k.is_string()) req.push_back(single_quoted(k.get<std::string>()));
    return req.empty() ? "an object" : "an object with " + join(req, ", ", " and ");
  }
  if (auto it = branch.find("type"); it != branch.end() && it->is_string()) return "a " + it->get<std::string>();
  return "a value";
}

// The string constant of a branch's "type" property, if it has one.
std::optional<std::string> discriminator(const json& branch) {
  auto props = branch.find("properties");
  if (props == branch.end() || !props->is_object()) return std::nullopt;
  auto t = props->find("type");
  if (t == props->end() || !t->is_object()) return std::nullopt;
  auto c = t->find("const");
  if (c == t->end() || !c->is_string()) return std::nullopt;
  return c->get<std::string>();
}

// ---------------------------------------------------------------- diagnostics

struct diag {
  tokens path;
  std::string message;
  bool required = false;  // a missing required property (path ends in its name)
  bool unknown = false;   // a property the schema does not know
};

enum class error_kind { leaf, wrapper, required, dependency, unknown, one_of, one_of_many };

error_kind classify(const std::string& d) {
  auto starts = [&](std::string_view p) { return d.rfind(p, 0) == 0; };
  if (starts("Missing required property '")) return error_kind::required;
  if (starts("Missing dependency '")) return error_kind::dependency;
  if (starts("Object contains a property that could not be validated")) return error_kind::unknown;
  if (starts("Failed to validate against any child schemas allowed by oneOf")) return error_kind::one_of;
  if (starts("Failed to validate against exactly one child schema")) return error_kind::one_of_many;
  if (starts("Failed to validate against schema associated with property name") ||
      starts("Failed to validate item #") || starts("Failed to validate against additional") ||
      starts("Failed to validate against child schema") || starts("Failed to validate against dependent") ||
      starts("Failed to validate against a conditional") ||
      starts("Failed to validate against schema associated with pattern") ||
      starts("Failed to validate against any schemas allowed by anyOf"))
    return error_kind::wrapper;
  return error_kind::leaf;
}

// The name quoted in a valijson message ("Missing required property 'x'."):
// from the first single quote to the last.
std::string quoted_name(const std::string& d) {
  auto a = d.find('\'');
  auto b = d.rfind('\'');
  return (a == std::string::npos || b <= a) ? std::string() : d.substr(a + 1, b - a - 1);
}

// valijson's context ("<root>", "[airfoil]", "[3]") as reference tokens.
tokens context_tokens(const std::vector<std::string>& context) {
  tokens out;
  for (std::size_t i = 1; i < context.size(); ++i) {
    const std::string& c = context[i];
    out.push_back(c.size() >= 2 && c.front() == '[' && c.back() == ']' ? c.substr(1, c.size() - 2) : c);
  }
  return out;
}

bool is_prefix(const tokens& a, const tokens& b) {  // a is a prefix of b (or equal)
  return a.size() <= b.size() && std::equal(a.begin(), a.end(), b.begin());
}

tokens concat(const tokens& a, const tokens& b) {
  tokens out = a;
  out.insert(out.end(), b.begin(), b.end());
  return out;
}

const json* value_at(const json& root, const tokens& path) {
  const json* v = &root;
  for (const auto& t : path) {
    if (v->is_object()) {
      auto it = v->find(t);
      if (it == v->end()) return nullptr;
      v = &*it;
    } else if (v->is_array()) {
      std::size_t i = 0;
      auto r = std::from_chars(t.data(), t.data() + t.size(), i);
      if (r.ec != std::errc() || r.ptr != t.data() + t.size() || i >= v->size()) return nullptr;
      v = &(*v)[i];
    } else {
      return nullptr;
    }
  }
  return v;
}

class explainer {
 public:
  explicit explainer(const schema_set& s) : s_(s) {}

  // Validates `value` (found at `prefix` in the document) against `schema`,
  // whose JSON is `node`, and appends one diag per failing leaf.
  void explain(const valijson::Schema& schema, const schema_ref& node, const json& value,
               const tokens& prefix, std::vector<diag>& out) const {
    valijson::ValidationResults results;
    valijson::Validator validator;
    valijson::adapters::NlohmannJsonAdapter target(value);
    if (validator.validate(schema, target, &results)) return;

    std::vector<std::pair<tokens, std::string>> errors;
    for (const auto& e : results) errors.emplace_back(context_tokens(e.context), e.description);

    // Outermost failed oneOf nodes: everything under them is re-explained.
    std::vector<tokens> markers;
    for (const auto& [path, d] : errors)
      if (classify(d) == error_kind::one_of) markers.push_back(path);
    auto covered = [&](const tokens& path, bool strictly) {
      return std::any_of(markers.begin(), markers.end(), [&](const tokens& m) {
        return is_prefix(m, path) && (!strictly || m.size() < path.size());
      });
    };

    std::set<tokens> refined;
    for (const auto& [path, d] : errors) {
      const error_kind kind = classify(d);
      if (kind == error_kind::one_of) {
        if (covered(path, true) || !refined.insert(path).second) continue;
        auto at = walk(node, value, path);
        const json* v = value_at(value, path);
        if (at && v) refine(*at, *v, concat(prefix, path), out);
        else out.push_back({concat(prefix, path), "does not match any allowed form"});
        continue;
      }
      if (covered(path, false)) continue;
      const tokens full = concat(prefix, path);
      switch (kind) {
        case error_kind::wrapper:
          break;
        case error_kind::required:
          out.push_back({concat(full, {quoted_name(d)}), "is required", true, false});
          break;
        case error_kind::dependency: {
          const std::string missing = quoted_name(d);
          std::string because;
          auto at = walk(node, value, path);
          const json* v = value_at(value, path);
          if (at && v && v->is_object()) {
            if (auto deps = at->node->find("dependencies"); deps != at->node->end() && deps->is_object())
              for (auto it = deps->begin(); it != deps->end(); ++it)
                if (v->contains(it.key()) && it->is_array() &&
                    std::find(it->begin(), it->end(), json(missing)) != it->end())
                  because = it.key();
          }
          out.push_back({concat(full, {missing}),
                         because.empty() ? "is required" : "is required when " + single_quoted(because) + " is given",
                         true, false});
          break;
        }
        case error_kind::unknown:
          unknown_properties(node, value, path, full, out);
          break;
        case error_kind::one_of_many:
          out.push_back({full, "matches more than one allowed form"});
          break;
        case error_kind::leaf:
        case error_kind::one_of: {
          auto at = walk(node, value, path);
          std::string rule = at ? rule_text(s_, *at->node, value_at(value, path)) : std::string();
          out.push_back({full, rule.empty() ? printable(d, 200) : rule});
          break;
        }
      }
    }
  }

 private:
  // The schema node for `path` below `node`, following properties and items.
  std::optional<schema_ref> walk(const schema_ref& node, const json& value, const tokens& path) const {
    schema_ref at = node;
    const json* v = &value;
    for (const auto& t : path) {
      const json& n = *at.node;
      if (!n.is_object() || !v) return std::nullopt;
      if (v->is_object()) {
        auto props = n.find("properties");
        if (props != n.end() && props->is_object() && props->contains(t)) {
          at = s_.resolve((*props)[t], at.pointer + "/properties/" + escape_token(t));
        } else if (auto add = n.find("additionalProperties"); add != n.end() && add->is_object()) {
          at = s_.resolve(*add, at.pointer + "/additionalProperties");
        } else {
          return std::nullopt;
        }
        auto it = v->find(t);
        v = it == v->end() ? nullptr : &*it;
      } else if (v->is_array()) {
        auto items = n.find("items");
        if (items == n.end()) return std::nullopt;
        std::size_t i = 0;
        std::from_chars(t.data(), t.data() + t.size(), i);
        if (items->is_object()) {
          at = s_.resolve(*items, at.pointer + "/items");
        } else if (items->is_array() && i < items->size()) {
          at = s_.resolve((*items)[i], at.pointer + "/items/" + std::to_string(i));
        } else {
          return std::nullopt;
        }
        v = i < v->size() ? &(*v)[i] : nullptr;
      } else {
        return std::nullopt;
      }
    }
    return at;
  }

  void unknown_properties(const schema_ref& node, const json& value, const tokens& path, const tokens& full,
                          std::vector<diag>& out) const {
    auto at = walk(node, value, path);
    const json* v = value_at(value, path);
    if (!at || !v || !v->is_object()) {
      out.push_back({full, "contains an unknown property"});
      return;
    }
    std::vector<std::string> known;
    if (auto props = at->node->find("properties"); props != at->node->end() && props->is_object())
      for (auto it = props->begin(); it != props->end(); ++it) known.push_back(it.key());
    for (auto it = v->begin(); it != v->end(); ++it) {
      if (std::find(known.begin(), known.end(), it.key()) != known.end()) continue;
      std::string message = "unknown property " + single_quoted(it.key());
      std::string best;
      std::size_t best_distance = 3;
      for (const auto& k : known) {
        std::size_t d = edit_distance(it.key(), k);
        if (d < best_distance && d <= std::max<std::size_t>(1, k.size() / 3)) {
          best = k;
          best_distance = d;
        }
      }
      if (!best.empty()) message += " (did you mean " + single_quoted(best) + "?)";
      out.push_back({concat(full, {it.key()}), message, false, true});
    }
  }

  // A failed oneOf at `path`: pick the branch the user meant and explain it.
  void refine(const schema_ref& node, const json& value, const tokens& path, std::vector<diag>& out) const {
    struct candidate {
      schema_ref ref;
      std::string branch_pointer;
    };
    std::vector<candidate> all;
    const json& branches = node.node->at("oneOf");
    for (std::size_t i = 0; i < branches.size(); ++i) {
      std::string p = node.pointer + "/oneOf/" + std::to_string(i);
      all.push_back({s_.resolve(branches[i], p), p});
    }
    std::vector<candidate> typed;
    for (const auto& c : all)
      if (type_compatible(*c.ref.node, value)) typed.push_back(c);

    std::vector<std::string> consts;  // discriminator values, in schema order
    bool discriminated = !all.empty();
    for (const auto& c : all) {
      auto d = discriminator(*c.ref.node);
      if (!d) discriminated = false;
      else if (std::find(consts.begin(), consts.end(), *d) == consts.end()) consts.push_back(*d);
    }

    if (typed.empty()) {
      if (discriminated) {
        out.push_back({path, "must be an object with \"type\" one of " + join(consts, ", ", ", ")});
      } else {
        std::vector<std::string> alts;
        for (const auto& c : all) alts.push_back(alternative_text(*c.ref.node));
        out.push_back({path, "must be " + join(alts, ", ", " or ")});
      }
      return;
    }
    if (discriminated && value.is_object()) {
      auto t = value.find("type");
      if (t == value.end()) {
        out.push_back({concat(path, {"type"}), "is required: one of " + join(consts, ", ", ", "), true, false});
        return;
      }
      std::vector<candidate> matching;
      for (const auto& c : typed)
        if (t->is_string() && discriminator(*c.ref.node) == t->get<std::string>()) matching.push_back(c);
      if (matching.empty()) {
        out.push_back({concat(path, {"type"}), "must be one of " + join(consts, ", ", ", ")});
        return;
      }
      typed = std::move(matching);
    }

    std::vector<std::vector<diag>> found(typed.size());
    for (std::size_t i = 0; i < typed.size(); ++i) {
      const valijson::Schema* schema = s_.branch(typed[i].branch_pointer);
      if (schema) explain(*schema, typed[i].ref, value, path, found[i]);
    }
    if (typed.size() > 1) {
      // Several forms share the discriminator (naca4 by code or by parameters;
      // coordinates as points or as .dat text). If each fails only for want of
      // its own properties, say what would do; otherwise report the form that
      // fits what the user wrote (fewest unknown properties, then fewest errors).
      bool only_missing = std::all_of(found.begin(), found.end(), [](const std::vector<diag>& f) {
        return !f.empty() && std::all_of(f.begin(), f.end(), [](const diag& d) { return d.required; });
      });
      if (only_missing) {
        std::vector<std::string> options;
        for (const auto& f : found) {
          std::vector<std::string> names;
          for (const auto& d : f) names.push_back(single_quoted(d.path.back()));
          options.push_back(join(names, ", ", " and "));
        }
        out.push_back({path, "needs " + join(options, ", ", " or "), true, false});
        return;
      }
    }
    std::size_t best = 0;
    auto score = [&](std::size_t i) {
      auto unknown = std::count_if(found[i].begin(), found[i].end(), [](const diag& d) { return d.unknown; });
      return std::make_pair(static_cast<std::size_t>(unknown), found[i].size());
    };
    for (std::size_t i = 1; i < typed.size(); ++i)
      if (score(i) < score(best)) best = i;
    if (found[best].empty()) {
      out.push_back({path, "does not match any allowed form"});
      return;
    }
    out.insert(out.end(), found[best].begin(), found[best].end());
  }

  const schema_set& s_;
};

std::vector<field_error> to_field_errors(const std::vector<diag>& diags) {
  std::vector<field_error> out;
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& d : diags) {
    field_error e{to_pointer(d.path), d.message};
    if (!seen.insert({e.pointer, e.message}).second) continue;
    if (out.size() == max_errors) break;
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<diag> explain_document(const schema_set& s, const json& document) {
  std::vector<diag> diags;
  try {
    explainer(s).explain(s.root(), s.root_ref(), document, {}, diags);
  } catch (const std::exception& e) {
    // valijson is not expected to throw on any document; if it does, the
    // document is still rejected, with the reason.
    diags.push_back({{}, std::string("could not be validated: ") + printable(e.what(), 200)});
  }
  return diags;
}

// ---------------------------------------------------------------- defaults

// Fills every "default" of the schema into `value` (which is valid), taking
// for a oneOf the branch that the value satisfies.
void fill_defaults(const schema_set& s, const schema_ref& node, json& value) {
  const json& n = *node.node;
  if (!n.is_object()) return;
  if (auto one_of = n.find("oneOf"); one_of != n.end() && one_of->is_array()) {
    for (std::size_t i = 0; i < one_of->size(); ++i) {
      std::string p = node.pointer + "/oneOf/" + std::to_string(i);
      const valijson::Schema* schema = s.branch(p);
      if (schema && validates(*schema, value)) {
        fill_defaults(s, s.resolve((*one_of)[i], p), value);
        return;
      }
    }
    return;
  }
  if (!value.is_object()) return;
  auto props = n.find("properties");
  if (props == n.end() || !props->is_object()) return;
  for (auto it = props->begin(); it != props->end(); ++it) {
    schema_ref sub = s.resolve(*it, node.pointer + "/properties/" + escape_token(it.key()));
    if (!value.contains(it.key())) {
      if (it->contains("default")) value[it.key()] = (*it)["default"];
      else if (sub.node->contains("default")) value[it.key()] = (*sub.node)["default"];
    }
    if (value.contains(it.key())) fill_defaults(s, sub, value[it.key()]);
  }
}

// ---------------------------------------------------------------- .dat files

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

namespace {

// ---------------------------------------------------------------- checks and conversion

std::size_t distinct_points(std::vector<solver::vec2> points) {
  std::sort(points.begin(), points.end(),
            [](const solver::vec2& a, const solver::vec2& b) { return a.x < b.x || (a.x == b.x && a.y < b.y); });
  auto last = std::unique(points.begin(), points.end(),
                          [](const solver::vec2& a, const solver::vec2& b) { return a.x == b.x && a.y == b.y; });
  return static_cast<std::size_t>(last - points.begin());
}

solver::vec2 to_vec2(const json& a) { return {a.at(0).get<double>(), a.at(1).get<double>()}; }

solver::naca_trailing_edge trailing_edge_of(const json& airfoil) {
  return airfoil.value("trailing_edge", "standard_closed") == "closed_form"
             ? solver::naca_trailing_edge::closed_form
             : solver::naca_trailing_edge::standard_closed;
}

// Checks what the schema cannot express, on the schema-valid `document`, and
// builds the airfoil. `normalized` has the defaults filled in.
std::optional<solver::airfoil> check_airfoil(const json& document, const json& normalized, std::vector<diag>& out) {
  const json& given = document.at("airfoil");
  const json& a = normalized.at("airfoil");
  const std::string type = a.at("type").get<std::string>();
  if (type == "naca4") {
    solver::naca4 n;
    n.trailing_edge = trailing_edge_of(a);
    if (a.contains("code")) {
      const std::string code = a.at("code").get<std::string>();
      const int m = code[0] - '0', p = code[1] - '0', t = (code[2] - '0') * 10 + (code[3] - '0');
      if (t == 0) {
        out.push_back({{"airfoil", "code"}, "the thickness digits (the last two) must not be 00"});
        return std::nullopt;
      }
      if (m > 0 && p == 0) {
        out.push_back({{"airfoil", "code"},
                       "a cambered section (first digit > 0) needs a camber position (second digit) of 1 to 9"});
        return std::nullopt;
      }
      n.camber = m / 100.0;
      n.camber_position = m > 0 ? p / 10.0 : 0.0;
      n.thickness = t / 100.0;
    } else {
      n.camber = a.at("camber").get<double>();
      n.camber_position = a.at("camber_position").get<double>();
      n.thickness = a.at("thickness").get<double>();
      if (n.camber > 0 && !(n.camber_position > 0)) {
        out.push_back({{"airfoil", "camber_position"}, "must be > 0 when camber > 0"});
        return std::nullopt;
      }
    }
    return n;
  }
  if (type == "joukowski") {
    solver::joukowski j;
    j.center = to_vec2(a.at("center"));
    j.radius = a.at("radius").get<double>();
    const double offset = std::hypot(j.center.x, j.center.y);
    if (!(offset < j.radius)) {
      tokens where = given.contains("radius") || !given.contains("center") ? tokens{"airfoil", "radius"}
                                                                         : tokens{"airfoil", "center"};
      out.push_back({where, "the circle must enclose the origin: radius " + number_text(j.radius) +
                                " must exceed |center| = " + number_text(offset)});
      return std::nullopt;
    }
    return j;
  }
  // coordinates
  solver::coordinates c;
  if (a.contains("points")) {
    for (const auto& p : a.at("points")) c.points.push_back(to_vec2(p));
    if (distinct_points(c.points) < 3) {
      out.push_back({{"airfoil", "points"}, "must contain at least 3 distinct points"});
      return std::nullopt;
    }
    return c;
  }
  dat_airfoil dat = parse_dat(a.at("dat").get<std::string>());
  if (!dat.error.empty()) {
    out.push_back({{"airfoil", "dat"}, dat.error});
    return std::nullopt;
  }
  for (const auto& p : dat.points) {
    if (std::abs(p.x) > max_coordinate || std::abs(p.y) > max_coordinate) {
      out.push_back({{"airfoil", "dat"}, "coordinates must be between -1000000 and 1000000"});
      return std::nullopt;
    }
  }
  if (distinct_points(dat.points) < 3) {
    out.push_back({{"airfoil", "dat"}, "must contain at least 3 distinct points"});
    return std::nullopt;
  }
  c.points = std::move(dat.points);
  return c;
}

// The panel split: upper_panels/lower_panels when given (their sum checked
// against the memory limit and against panels), else panels split evenly.
// Rewrites the three properties of `normalized` to agree.
std::optional<solver::paneling> check_panels(const json& document, json& normalized, std::vector<diag>& out) {
  solver::paneling p;
  p.control_point = normalized.at("control_point").get<double>();
  if (document.contains("upper_panels")) {
    p.upper = document.at("upper_panels").get<int>();
    p.lower = document.at("lower_panels").get<int>();
    const int sum = p.upper + p.lower;
    if (sum > 2000) {
      out.push_back({{"upper_panels"}, "upper_panels + lower_panels must be ≤ 2000 (is " + std::to_string(sum) + ")"});
      return std::nullopt;
    }
    if (document.contains("panels") && document.at("panels").get<int>() != sum) {
      out.push_back({{"panels"}, "must equal upper_panels + lower_panels = " + std::to_string(sum) +
                                     " (or be left out)"});
      return std::nullopt;
    }
    if (sum % 2 == 0) normalized["panels"] = sum;
    else normalized.erase("panels");
  } else {
    const int n = normalized.at("panels").get<int>();
    p.upper = p.lower = n / 2;
    normalized["upper_panels"] = p.upper;
    normalized["lower_panels"] = p.lower;
  }
  return p;
}

// The grid square must hold the airfoil (leading edge at the origin,
// trailing edge at (1, 0)) with a quarter-chord margin on every side, the
// same rule as solver::validate.
bool check_domain(const json& document, const json& normalized, std::vector<diag>& out) {
  const json& dom = normalized.at("domain");
  const double size = dom.at("size").get<double>();
  const solver::vec2 center = to_vec2(dom.at("center"));
  const double half = 0.5 * size;
  if (!(center.x - half > -0.25 || center.x + half < 1.25 || std::abs(center.y) > half - 0.25)) return true;
  const json& given = document.contains("domain") ? document.at("domain") : json::object();
  tokens where = given.contains("size") ? tokens{"domain", "size"}
                 : given.contains("center") ? tokens{"domain", "center"}
                                            : tokens{"domain"};
  out.push_back({where, "the square must contain the airfoil with a quarter-chord margin (x from -0.25 to 1.25, "
                        "y from -0.25 to 0.25); size " + number_text(size) + " centred at [" +
                            number_text(center.x) + ", " + number_text(center.y) + "] spans x from " +
                            number_text(center.x - half) + " to " + number_text(center.x + half) +
                            ", y from " + number_text(center.y - half) + " to " + number_text(center.y + half)});
  return false;
}

solver::headwind onset_of(const json& o) {
  const std::string type = o.at("type").get<std::string>();
  const double speed = o.at("speed").get<double>();
  if (type == "linear_shear") return solver::linear_shear{speed, o.at("shear").get<double>()};
  if (type == "gaussian")
    return solver::gaussian_jet{speed, o.at("amplitude").get<double>(), o.at("width").get<double>()};
  return solver::uniform_flow{speed};
}

solver::draft draft_of(const json& d) {
  solver::draft out;
  const std::string type = d.at("type").get<std::string>();
  out.shape = type == "linear"     ? solver::draft_shape::linear
              : type == "gaussian" ? solver::draft_shape::gaussian
              : type == "cosine"   ? solver::draft_shape::cosine
              : type == "sine"     ? solver::draft_shape::sine
                                   : solver::draft_shape::uniform;
  out.speed = d.at("speed").get<double>();
  out.shear = d.value("shear", 0.0);
  out.amplitude = d.value("amplitude", 0.0);
  out.width = d.value("width", 1.0);
  out.downward = d.value("direction", "down") != "up";
  return out;
}

// JSON Schema (draft 6 on) counts 100.0 as an integer; valijson does not. A
// copy of the document with every integral float (|v| <= 2^53) stored as an
// integer makes "panels": 100.0 acceptable, as the standard says. Iterative,
// so a deeply nested document cannot exhaust the stack.
json integral_floats_as_integers(const json& document) {
  json copy = document;
  std::vector<json*> stack{&copy};
  while (!stack.empty()) {
    json* v = stack.back();
    stack.pop_back();
    if (v->is_number_float()) {
      const double d = v->get<double>();
      if (std::isfinite(d) && d == std::floor(d) && std::abs(d) <= 9007199254740992.0)
        *v = static_cast<std::int64_t>(d);
    } else if (v->is_structured()) {
      for (auto& child : *v) stack.push_back(&child);
    }
  }
  return copy;
}

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json numbers(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(number_or_null(x));
  return a;
}

}  // namespace

// ---------------------------------------------------------------- public API

parsed_case parse_case(const json& submitted) {
  parsed_case result;
  const schema_set& s = case_schemas();
  const json document = integral_floats_as_integers(submitted);
  std::vector<diag> diags = explain_document(s, document);
  if (!diags.empty()) {
    result.errors = to_field_errors(diags);
    return result;
  }

  json normalized = document;
  fill_defaults(s, s.root_ref(), normalized);

  solver::solve_case c;
  auto shape = check_airfoil(document, normalized, diags);
  auto panels = check_panels(document, normalized, diags);
  check_domain(document, normalized, diags);
  if (!diags.empty()) {
    result.errors = to_field_errors(diags);
    return result;
  }
  c.shape = std::move(*shape);
  c.panels = *panels;
  c.alpha_deg = normalized.at("alpha_deg").get<double>();
  c.onset = onset_of(normalized.at("onset"));
  if (normalized.contains("draft")) c.vertical_draft = draft_of(normalized.at("draft"));
  const json& dom = normalized.at("domain");
  c.grid_domain.size = dom.at("size").get<double>();
  c.grid_domain.grid = dom.at("grid").get<int>();
  c.grid_domain.center = to_vec2(dom.at("center"));
  const json& it = normalized.at("iteration");
  c.iterate.max = it.at("max").get<int>();
  c.iterate.tolerance = it.at("tolerance").get<double>();
  c.iterate.relaxation = it.at("relaxation").get<double>();
  const json& ref = normalized.at("reference");
  c.cp_reference.stagnation_streamline = ref.is_string();
  if (ref.is_object()) c.cp_reference.speed = ref.at("speed").get<double>();
  c.want_field = normalized.at("output").at("field").get<bool>();

  result.value = std::move(c);
  result.normalized = std::move(normalized);
  return result;
}

json result_to_json(const solver::solve_result& r, const json& normalized_case) {
  json j;
  j["cl"] = number_or_null(r.cl);
  j["cd"] = number_or_null(r.cd);
  j["cm_le"] = number_or_null(r.cm_le);
  j["cm_c4"] = number_or_null(r.cm_c4);
  j["zero_lift_angle_deg"] = number_or_null(r.zero_lift_angle_deg);
  j["converged"] = r.converged;
  j["status"] = solver::to_string(r.status);
  j["message"] = r.message;
  j["iterations"] = std::max(0, r.iterations);
  j["residual_history"] = numbers(r.residual_history);
  j["reference"] = {{"kind", r.reference_is_stagnation ? "stagnation_streamline" : "fixed"},
                    {"speed", number_or_null(r.reference_speed)},
                    {"u_upstream", number_or_null(r.u_upstream)},
                    {"x_upstream", number_or_null(r.x_upstream)},
                    {"y_upstream", number_or_null(r.y_upstream)}};
  auto surface = [](const solver::surface_cp& sc) {
    return json{{"x", numbers(sc.x)}, {"y", numbers(sc.y)}, {"cp", numbers(sc.cp)}};
  };
  j["surface"] = {{"upper", surface(r.upper)}, {"lower", surface(r.lower)}};
  std::vector<double> nx, ny;
  for (const auto& p : r.nodes) {
    nx.push_back(p.x);
    ny.push_back(p.y);
  }
  j["panels"] = {{"x", numbers(r.x)},
                 {"y", numbers(r.y)},
                 {"sigma", numbers(r.sigma)},
                 {"gamma", numbers(r.gamma)},
                 {"vs", numbers(r.vs)},
                 {"cp", numbers(r.cp)},
                 {"nodes_x", numbers(nx)},
                 {"nodes_y", numbers(ny)},
                 {"lower_count", std::max(0, r.lower_panels)},
                 {"upper_count", std::max(0, r.upper_panels)}};
  j["case"] = normalized_case.is_object() ? normalized_case : json::object();
  if (r.field) {
    const solver::grid_field& f = *r.field;
    json inside = json::array();
    for (unsigned char b : f.inside) inside.push_back(b != 0);
    j["field"] = {{"n", std::max(0, f.n)},
                  {"x", numbers(f.x)},
                  {"y", numbers(f.y)},
                  {"u", numbers(f.u)},
                  {"v", numbers(f.v)},
                  {"onset_vorticity", numbers(f.onset_vorticity)},
                  {"vorticity", numbers(f.vorticity)},
                  {"stream_function", numbers(f.stream_function)},
                  {"inside", std::move(inside)}};
  }
  j["solver"] = {{"name", "shearfoil"}, {"version", std::string(version())}};
  return j;
}

std::string_view version() { return SHEARFOIL_VERSION; }

std::vector<field_error> check_against_schema(std::string_view schema_path, const json& document) {
  return to_field_errors(explain_document(schemas(schema_path), document));
}

std::string summarize(const std::vector<field_error>& errors) {
  if (errors.empty()) return {};
  const field_error& e = errors.front();
  std::string out = (e.pointer.empty() ? std::string("(root)") : printable(e.pointer, 200)) + ": " + e.message;
  if (errors.size() > 1)
    out += " (and " + std::to_string(errors.size() - 1) + " more)";
  return out;
}

}  // namespace shearfoil::server
