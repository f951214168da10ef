// Checks JSON documents against the embedded JSON Schemas (valijson) and
// explains every failure as one field_error per failing field; fills a valid
// document's schema defaults.
//
// This is the only translation unit that includes valijson (it compiles
// slowly). The schemas are schema/case.schema.json and schema/result.schema.json
// as embedded for validation (validation/*.schema.json: without their
// descriptions, see strip_schema.cpp), parsed once per process into immutable objects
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

#include "contract/schema_check.hpp"

#include <algorithm>
#include <charconv>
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
#include "contract/detail.hpp"

namespace shearfoil::contract {
namespace {

using json = nlohmann::json;
using detail::diag;
using detail::escape_token;
using detail::has_type;
using detail::number_text;
using detail::printable;
using detail::tokens;
using detail::value_text;

constexpr std::size_t max_errors = 100;  // per document; the rest are dropped

// ---------------------------------------------------------------- text helpers

std::string to_pointer(const tokens& path) {
  std::string out;
  for (const auto& t : path) {
    out += '/';
    out += escape_token(t);
  }
  return out;
}

std::string single_quoted(std::string_view s) { return "'" + printable(s) + "'"; }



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
  // Reads the validator's copy of the schema ("validation/case.schema.json",
  // embedded by the build: the schema without its descriptions, about a third
  // of the bytes to parse). Rules and defaults need no description.
  explicit schema_set(std::string_view asset_path) {
    auto text = find_asset(validation_copy(asset_path));
    if (!text) throw std::runtime_error("embedded schema not found: " + validation_copy(asset_path));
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
  // "schema/case.schema.json" -> "validation/case.schema.json".
  static std::string validation_copy(std::string_view asset_path) {
    const auto slash = asset_path.rfind('/');
    return "validation/" + std::string(asset_path.substr(slash == std::string_view::npos ? 0 : slash + 1));
  }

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

// Valid documents (nearly every one) take the cheap path: one validation that
// stops at the first failure and collects nothing. Only a document that fails
// is validated again with the error list and explained.
std::vector<diag> explain_document(const schema_set& s, const json& document) {
  std::vector<diag> diags;
  try {
    const valijson::Schema& root = s.root_for(document);
    if (validates(root, document)) return diags;
    explainer(s).explain(root, s.root_ref(), document, {}, diags);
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
}  // namespace

namespace detail {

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

bool has_type(const json& node, std::string_view type) {
  auto it = node.find("type");
  return it != node.end() && it->is_string() && it->get<std::string>() == type;
}

std::vector<diag> explain_case(const json& document) { return explain_document(case_schemas(), document); }

void fill_case_defaults(json& document) {
  const schema_set& s = case_schemas();
  fill_defaults(s, s.root_ref(), document);
}

std::vector<field_error> field_errors_of(const std::vector<diag>& diags) { return to_field_errors(diags); }

}  // namespace detail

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

}  // namespace shearfoil::contract
