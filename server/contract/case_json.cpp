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
#include <functional>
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
#include "contract/viscous_json.hpp"
#include "contract/windfield_detail.hpp"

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

using detail::escape_token;  // RFC 6901 (windfield.cpp)

std::string to_pointer(const tokens& path) {
  std::string out;
  for (const auto& t : path) {
    out += '/';
    out += escape_token(t);
  }
  return out;
}

using detail::printable;  // (windfield.cpp)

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
//
// Lazy parts. A schema node marked "x-shearfoil-lazy": true (a property, or a
// oneOf branch with a "type" discriminator) is left out of the schema that
// validates documents which do not use it: the wind_field onset and the
// sweeps nearly double the case schema, and a plain case should not pay for
// parsing them (`shearfoil solve` is one process per case). Such documents are
// validated against a copy of the schema with the marked properties removed
// and the marked branches replaced by {"not": {}} (branch indices, and so
// branch pointers, stay the same); a document that uses a marked part (has
// the property, or the branch's discriminator) gets the whole schema, built
// on first use. Either way rules and defaults are written from the whole
// schema's JSON, so messages list every alternative.
class schema_set {
 public:
  explicit schema_set(std::string_view asset_path) {
    auto text = find_asset(asset_path);
    if (!text) throw std::runtime_error("embedded schema not found: " + std::string(asset_path));
    doc_ = json::parse(*text);  // a build bug if this throws
    collect_lazy(doc_, "", {});
    if (lazy_.empty()) {
      populate(doc_, root_);
    } else {
      json pruned = doc_;
      for (const auto& l : lazy_) {
        json& node = pruned.at(json::json_pointer(l.schema_pointer));
        if (l.discriminator.empty()) pruned.at(json::json_pointer(l.parent_pointer)).erase(l.property);
        else node = json{{"not", json::object()}};
      }
      populate(pruned, root_);
    }
  }
  schema_set(const schema_set&) = delete;
  schema_set& operator=(const schema_set&) = delete;

  const json& doc() const { return doc_; }

  // The valijson schema to validate `document` with: the one without the lazy
  // parts unless the document uses one of them.
  const valijson::Schema& root_for(const json& document) const {
    if (lazy_.empty() || !uses_lazy_part(document)) return root_;
    std::lock_guard lock(full_mutex_);
    if (!full_) {
      auto schema = std::make_unique<valijson::Schema>();
      populate(doc_, *schema);
      full_ = std::move(schema);
    }
    return *full_;
  }

  const valijson::Schema* branch(const std::string& pointer) const {
    if (!is_branch(pointer)) return nullptr;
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
  // A lazy part: at document path `path`, either the property `property`
  // (discriminator empty) or a oneOf branch chosen by "type": discriminator.
  struct lazy_part {
    std::string schema_pointer;  // the marked node
    std::string parent_pointer;  // its "properties" object (for a property)
    std::string property;
    std::string discriminator;
    tokens path;                 // where in a document the part applies
  };

  static void populate(const json& document, valijson::Schema& schema) {
    valijson::SchemaParser parser(valijson::SchemaParser::kDraft7);
    valijson::adapters::NlohmannJsonAdapter adapter(document);
    parser.populateSchema(adapter, schema);
  }

  static bool marked(const json& node) {
    auto it = node.find("x-shearfoil-lazy");
    return it != node.end() && it->is_boolean() && it->get<bool>();
  }

  // Finds the marks along "properties" (top level of the document only goes
  // as deep as properties nest; definitions reached through $ref are not
  // followed, so marks belong on the referring node).
  void collect_lazy(const json& node, const std::string& pointer, const tokens& path) {
    if (!node.is_object()) return;
    if (auto one_of = node.find("oneOf"); one_of != node.end() && one_of->is_array()) {
      for (std::size_t i = 0; i < one_of->size(); ++i) {
        const json& b = (*one_of)[i];
        if (!b.is_object() || !marked(b)) continue;
        const std::string p = pointer + "/oneOf/" + std::to_string(i);
        auto d = discriminator(*resolve(b, p).node);
        if (!d) throw std::runtime_error("schema: a lazy oneOf branch needs a \"type\" discriminator at " + p);
        lazy_.push_back({p, {}, {}, *d, path});
      }
    }
    auto props = node.find("properties");
    if (props == node.end() || !props->is_object()) return;
    for (auto it = props->begin(); it != props->end(); ++it) {
      const std::string p = pointer + "/properties/" + escape_token(it.key());
      tokens child = path;
      child.push_back(it.key());
      if (it->is_object() && marked(*it)) {
        lazy_.push_back({p, pointer + "/properties", it.key(), {}, path});
        continue;
      }
      collect_lazy(*it, p, child);
    }
  }

  static const json* at_path(const json& document, const tokens& path) {
    const json* v = &document;
    for (const auto& t : path) {
      if (!v->is_object()) return nullptr;
      auto it = v->find(t);
      if (it == v->end()) return nullptr;
      v = &*it;
    }
    return v;
  }

  bool uses_lazy_part(const json& document) const {
    for (const auto& l : lazy_) {
      const json* v = at_path(document, l.path);
      if (!v || !v->is_object()) continue;
      if (l.discriminator.empty()) {
        if (v->contains(l.property)) return true;
      } else if (auto t = v->find("type"); t != v->end() && t->is_string() && t->get<std::string>() == l.discriminator) {
        return true;
      }
    }
    return false;
  }

  // Whether `pointer` names a oneOf branch of the schema ("/.../oneOf/2").
  bool is_branch(const std::string& pointer) const {
    const auto slash = pointer.rfind('/');
    if (slash == std::string::npos || slash < 6 || pointer.compare(slash - 6, 6, "/oneOf") != 0) return false;
    std::size_t index = 0;
    const char* first = pointer.data() + slash + 1;
    const char* last = pointer.data() + pointer.size();
    auto r = std::from_chars(first, last, index);
    if (r.ec != std::errc() || r.ptr != last || first == last) return false;
    try {
      const json& list = doc_.at(json::json_pointer(pointer.substr(0, slash)));
      return list.is_array() && index < list.size();
    } catch (const json::exception&) {
      return false;
    }
  }

  json doc_;
  valijson::Schema root_;
  std::vector<lazy_part> lazy_;
  mutable std::mutex full_mutex_;
  mutable std::unique_ptr<valijson::Schema> full_;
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
    explainer(s).explain(s.root_for(document), s.root_ref(), document, {}, diags);
  } catch (const std::exception& e) {
    // valijson is not expected to throw on any document; if it does, the
    // document is still rejected, with the reason.
    diags.push_back({{}, std::string("could not be validated: ") + printable(e.what(), 200)});
  }
  return diags;
}

// ---------------------------------------------------------------- defaults

// Whether a valid `value` can only be the branch `b`: its JSON type fits, its
// "type" discriminator (if any) matches, its required properties are present
// and (for additionalProperties false) it has no property the branch lacks.
bool plausible_branch(const json& b, const json& value) {
  if (!type_compatible(b, value)) return false;
  if (auto c = b.find("const"); c != b.end()) return *c == value;
  if (!value.is_object()) return true;
  if (auto d = discriminator(b)) {
    auto t = value.find("type");
    if (t == value.end() || !t->is_string() || t->get<std::string>() != *d) return false;
  }
  if (auto r = b.find("required"); r != b.end() && r->is_array())
    for (const auto& k : *r)
      if (k.is_string() && !value.contains(k.get<std::string>())) return false;
  auto add = b.find("additionalProperties");
  auto props = b.find("properties");
  if (add != b.end() && add->is_boolean() && !add->get<bool>() && props != b.end() && props->is_object())
    for (auto it = value.begin(); it != value.end(); ++it)
      if (!props->contains(it.key())) return false;
  return true;
}

// Fills every "default" of the schema into `value` (which is valid), taking
// for a oneOf the branch that the value satisfies: the one branch that fits
// it structurally (plausible_branch), so that no branch schema need be built
// for a valid case; only if that is ambiguous, the first branch it validates
// against.
void fill_defaults(const schema_set& s, const schema_ref& node, json& value) {
  const json& n = *node.node;
  if (!n.is_object()) return;
  if (auto one_of = n.find("oneOf"); one_of != n.end() && one_of->is_array()) {
    std::vector<std::size_t> fits;
    for (std::size_t i = 0; i < one_of->size(); ++i) {
      std::string p = node.pointer + "/oneOf/" + std::to_string(i);
      if (plausible_branch(*s.resolve((*one_of)[i], p).node, value)) fits.push_back(i);
    }
    if (fits.size() == 1) {
      std::string p = node.pointer + "/oneOf/" + std::to_string(fits[0]);
      fill_defaults(s, s.resolve((*one_of)[fits[0]], p), value);
      return;
    }
    for (std::size_t i : fits) {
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

// ---------------------------------------------------------------- wind fields and sweeps

// A value given in the case's units (SI default `si`, e.g. 250 ft as 76.2 m)
// written into `obj[key]` unless present: exactly the default when the unit
// is the one it is stated in, converted otherwise.
void default_in_units(json& obj, const char* key, double value_m, double value_ft, bool feet) {
  if (!obj.contains(key)) obj[key] = feet ? value_ft : value_m;
}

double metres(const json& v, double factor) { return v.get<double>() * factor; }

// solver messages "microburst.radius: must be > 0" -> (radius, rule).
std::pair<std::string, std::string> split_solver_message(const std::string& m) {
  auto colon = m.find(": ");
  std::string field = colon == std::string::npos ? std::string() : m.substr(0, colon);
  std::string rule = colon == std::string::npos ? m : m.substr(colon + 2);
  if (auto dot = field.rfind('.'); dot != std::string::npos) field = field.substr(dot + 1);
  return {field, rule};
}

// The wind_field onset of a schema-valid, default-filled case: fills the
// unit-dependent defaults into `onset` (the normalized onset) and builds the
// SI wind model. Appends errors (at /onset/...) instead when it cannot.
std::optional<wind_onset> check_wind_onset(json& onset, const windfield_resolver& resolver, std::vector<diag>& out) {
  wind_onset w;
  const json& units = onset.at("units");
  w.length_name = units.at("length").get<std::string>();
  w.speed_name = units.at("speed").get<std::string>();
  detail::length_unit_of(w.length_name, w.length);
  detail::speed_unit_of(w.speed_name, w.speed);
  const bool feet = w.length == solver::length_unit::ft;
  const double lf = solver::to_metres(w.length), sf = solver::to_metres_per_second(w.speed);
  // Speeds stated in m/s, converted to the case's speed unit for the echo.
  auto speed_default = [&](json& obj, const char* key, double mps) {
    if (obj.contains(key)) return;
    if (w.speed == solver::speed_unit::m_per_s) obj[key] = mps;
    else obj[key] = mps / sf;
  };

  default_in_units(onset, "chord", 3.048, 10.0, feet);
  speed_default(onset, "airspeed", 100.0);
  json& st = onset["station"];
  if (!st.is_object()) st = json::object();
  default_in_units(st, "x", 0.0, 0.0, feet);
  default_in_units(st, "altitude", 76.2, 250.0, feet);
  w.chord = metres(onset.at("chord"), lf);
  w.airspeed = onset.at("airspeed").get<double>() * sf;
  w.station_x_given = st.at("x").get<double>();
  w.station_altitude_given = st.at("altitude").get<double>();
  w.station = {w.station_x_given * lf, w.station_altitude_given * lf};
  w.direction = onset.at("direction").get<std::string>() == "-x" ? -1 : +1;
  w.rule = onset.at("interpolation").get<std::string>() == "four_corner" ? solver::interpolation::four_corner
                                                                          : solver::interpolation::bilinear;
  w.model_kind = onset.at("model").get<std::string>() == "uniform_center" ? solver::station_model::uniform_center
                                                                           : solver::station_model::rotational;

  json& field = onset["field"];
  const std::string type = field.at("type").get<std::string>();
  if (type == "microburst") {
    const solver::microburst_targets d{};
    auto length_default = [&](const char* key, double m) {
      if (!field.contains(key)) field[key] = feet ? m / solver::metres_per_foot : m;
    };
    length_default("radius", d.radius);
    speed_default(field, "max_outflow", d.max_outflow);
    length_default("max_outflow_altitude", d.max_outflow_altitude);
    length_default("outflow_depth", d.outflow_depth);
    length_default("x_center", d.x_center);
    solver::microburst_targets t;
    t.radius = metres(field.at("radius"), lf);
    t.max_outflow = field.at("max_outflow").get<double>() * sf;
    t.max_outflow_altitude = metres(field.at("max_outflow_altitude"), lf);
    t.outflow_depth = metres(field.at("outflow_depth"), lf);
    t.x_center = metres(field.at("x_center"), lf);
    try {
      w.model = std::make_shared<const solver::wind_model>(solver::make_microburst(t));
    } catch (const std::exception& e) {
      auto [name, rule] = split_solver_message(e.what());
      if (name.empty() || !field.contains(name)) name = "max_outflow_altitude";
      if (name == "max_outflow_altitude") rule = "must be below outflow_depth (" + value_text(field.at("outflow_depth")) + ")";
      out.push_back({{"onset", "field", name}, rule});
      return std::nullopt;
    }
  } else {
    solver::gridded_wind g;
    if (type == "grid") {
      std::vector<field_error> errors;
      detail::check_grid_members(field, "/onset/field", errors);
      for (auto& e : errors) {
        tokens path;
        for (std::size_t a = 1; a <= e.pointer.size();) {
          std::size_t b = e.pointer.find('/', a);
          if (b == std::string::npos) b = e.pointer.size();
          path.push_back(e.pointer.substr(a, b - a));
          a = b + 1;
        }
        out.push_back({path, e.message});
      }
      if (!errors.empty()) return std::nullopt;
      g = detail::grid_of(field);
      g.convert_to_si(w.length, w.speed);
    } else {  // stored
      const std::string id = field.at("id").get<std::string>();
      if (!resolver) {
        out.push_back({{"onset", "field", "id"}, "stored wind fields need the service"});
        return std::nullopt;
      }
      std::optional<json> stored;
      try {
        stored = resolver(id);
      } catch (const std::exception& e) {
        out.push_back({{"onset", "field", "id"}, "the wind field could not be read: " + printable(e.what(), 200)});
        return std::nullopt;
      }
      if (!stored) {
        out.push_back({{"onset", "field", "id"}, "no wind field with this id"});
        return std::nullopt;
      }
      parsed_windfield doc = parse_windfield(*stored);
      if (!doc.errors.empty()) {
        out.push_back({{"onset", "field", "id"}, "the stored wind field is not usable: " + summarize(doc.errors)});
        return std::nullopt;
      }
      g = gridded_wind_from_document(doc.normalized);
    }
    if (std::string e = g.validate(); !e.empty()) {
      out.push_back({{"onset", "field"}, e});
      return std::nullopt;
    }
    w.model = std::make_shared<const solver::wind_model>(std::move(g));
  }
  return w;
}

// The angles of a polar: a list, or from..to by step (to included when it
// lands on a step within 1e-9 step).
std::optional<std::vector<double>> polar_angles(const json& a, std::vector<diag>& out) {
  std::vector<double> alphas;
  if (a.is_array()) {
    for (const auto& v : a) alphas.push_back(v.get<double>());
    return alphas;
  }
  const double from = a.at("from").get<double>(), to = a.at("to").get<double>(), step = a.at("step").get<double>();
  if (to < from) {
    out.push_back({{"sweep", "alpha_deg", "to"}, "must be ≥ from (" + value_text(a.at("from")) + ")"});
    return std::nullopt;
  }
  const double steps = std::floor((to - from) / step + 1e-9);
  if (steps + 1 > 721) {
    out.push_back({{"sweep", "alpha_deg", "step"},
                   "gives " + number_text(steps + 1) + " angles from " + value_text(a.at("from")) + " to " +
                       value_text(a.at("to")) + "; at most 721"});
    return std::nullopt;
  }
  const int n = static_cast<int>(steps) + 1;
  for (int i = 0; i < n; ++i) alphas.push_back(from + i * step);
  if (std::abs(alphas.back() - to) <= 1e-9 * step) alphas.back() = to;
  return alphas;
}

// The flight path: x as a list or {from, to, count}, converted to m.
void flight_path(const json& sweep, double lf, sweep_plan& plan) {
  const json& x = sweep.at("x");
  if (x.is_array()) {
    for (const auto& v : x) plan.x_given.push_back(v.get<double>());
  } else {
    const double from = x.at("from").get<double>(), to = x.at("to").get<double>();
    const int count = x.at("count").get<int>();
    for (int i = 0; i < count; ++i)
      plan.x_given.push_back(count == 1 ? from : i + 1 == count ? to : from + (to - from) * i / (count - 1));
  }
  for (const auto& v : sweep.at("altitudes")) plan.altitudes_given.push_back(v.get<double>());
  for (double v : plan.x_given) plan.x.push_back(v * lf);
  for (double v : plan.altitudes_given) plan.altitudes.push_back(v * lf);
  plan.compare_uniform = sweep.at("compare_uniform").get<bool>();
}

}  // namespace

// ---------------------------------------------------------------- public API

const char* to_string(case_kind kind) {
  switch (kind) {
    case case_kind::single: return "single";
    case case_kind::station: return "station";
    case case_kind::polar: return "polar";
    case case_kind::flight: return "flight";
  }
  return "single";
}

parsed_case parse_case(const json& submitted, const windfield_resolver& resolver) {
  parsed_case result;
  const schema_set& s = case_schemas();
  const json document = integral_floats_as_integers(submitted);
  std::vector<diag> diags = explain_document(s, document);
  if (!diags.empty()) {
    result.errors = to_field_errors(diags);
    return result;
  }

  json normalized = document;
  const bool wind = has_type(document.at("onset"), "wind_field");
  if (wind) {
    // The seed's 50-chord square is the default with a wind field.
    json& dom = normalized["domain"];
    if (!dom.is_object()) dom = json::object();
    if (!dom.contains("size")) dom["size"] = 50;
  }
  fill_defaults(s, s.root_ref(), normalized);

  solver::solve_case c;
  auto shape = check_airfoil(document, normalized, diags);
  auto panels = check_panels(document, normalized, diags);
  check_domain(document, normalized, diags);
  std::optional<wind_onset> onset_wind;
  if (wind) {
    if (document.contains("draft"))
      diags.push_back({{"draft"}, "is not allowed with a wind_field onset (the field carries its own vertical wind)"});
    onset_wind = check_wind_onset(normalized["onset"], resolver, diags);
  }
  sweep_plan plan;
  case_kind kind = wind ? case_kind::station : case_kind::single;
  if (normalized.contains("sweep")) {
    const json& sw = normalized.at("sweep");
    if (sw.at("type").get<std::string>() == "polar") {
      kind = case_kind::polar;
      if (auto a = polar_angles(sw.at("alpha_deg"), diags)) plan.alphas_deg = std::move(*a);
    } else {
      kind = case_kind::flight;
      if (!wind) {
        diags.push_back({{"sweep", "type"}, "a flight sweep needs a wind_field onset"});
      } else {
        const solver::length_unit lu =
            normalized.at("onset").at("units").at("length").get<std::string>() == "ft" ? solver::length_unit::ft
                                                                                       : solver::length_unit::m;
        flight_path(sw, solver::to_metres(lu), plan);
        const std::size_t total = plan.x.size() * plan.altitudes.size();
        if (total > 2000)
          diags.push_back({{"sweep"}, "at most 2000 stations x altitudes in all (" + std::to_string(plan.x.size()) +
                                          " x " + std::to_string(plan.altitudes.size()) + " = " +
                                          std::to_string(total) + ")"});
      }
    }
  }
  if (!diags.empty()) {
    result.errors = to_field_errors(diags);
    return result;
  }
  c.shape = std::move(*shape);
  c.panels = *panels;
  c.alpha_deg = normalized.at("alpha_deg").get<double>();
  if (!wind) c.onset = onset_of(normalized.at("onset"));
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
  c.viscous = viscous_options_of(normalized);

  result.value = std::move(c);
  result.normalized = std::move(normalized);
  result.kind = kind;
  result.wind = std::move(onset_wind);
  result.sweep = std::move(plan);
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
  if (r.viscous) j["viscous"] = viscous_to_json(*r.viscous);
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
