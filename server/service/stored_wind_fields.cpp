// Wind-field ids, metadata and the store resolver (see stored_wind_fields.hpp).
#include "service/stored_wind_fields.hpp"

#include <charconv>
#include <map>
#include <mutex>

#include "service/logging.hpp"

namespace shearfoil::server {

namespace {
constexpr std::string_view id_prefix = "wf_";
}

std::string wind_field_id_text(std::int64_t id) { return std::string(id_prefix) + std::to_string(id); }

std::optional<std::int64_t> parse_wind_field_id(std::string_view text) {
  if (!text.starts_with(id_prefix)) return std::nullopt;
  text.remove_prefix(id_prefix.size());
  if (text.empty() || text.size() > 18 || text[0] == '0') return std::nullopt;
  std::int64_t v = 0;
  auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (ec != std::errc() || p != text.data() + text.size() || v <= 0) return std::nullopt;
  return v;
}

std::optional<windfield_meta> wind_field_meta_of(const nlohmann::json& doc) {
  if (!doc.is_object()) return std::nullopt;
  windfield_meta m;
  auto number = [&](const char* key, double& out) {
    auto it = doc.find(key);
    if (it == doc.end() || !it->is_number()) return false;
    out = it->get<double>();
    return true;
  };
  auto integer = [&](const char* key, int& out) {
    auto it = doc.find(key);
    if (it == doc.end() || !it->is_number_integer()) return false;
    out = it->get<int>();
    return true;
  };
  if (!number("x0", m.x0) || !number("z0", m.z0) || !number("dx", m.dx) || !number("dz", m.dz) ||
      !integer("nx", m.nx) || !integer("nz", m.nz))
    return std::nullopt;
  if (auto it = doc.find("name"); it != doc.end() && it->is_string()) m.name = it->get<std::string>();
  if (auto u = doc.find("units"); u != doc.end() && u->is_object()) {
    if (auto l = u->find("length"); l != u->end() && l->is_string()) m.length_unit = l->get<std::string>();
    if (auto s = u->find("speed"); s != u->end() && s->is_string()) m.speed_unit = s->get<std::string>();
  }
  return m;
}

nlohmann::json wind_field_meta_json(const windfield_meta& m) {
  const std::string id = wind_field_id_text(m.id);
  return {{"id", id},
          {"name", m.name},
          {"units", {{"length", m.length_unit}, {"speed", m.speed_unit}}},
          {"nx", m.nx},
          {"nz", m.nz},
          {"nodes", static_cast<std::int64_t>(m.nx) * m.nz},
          {"x0", m.x0},
          {"z0", m.z0},
          {"dx", m.dx},
          {"dz", m.dz},
          {"x_max", m.x0 + (m.nx - 1) * m.dx},
          {"z_max", m.z0 + (m.nz - 1) * m.dz},
          {"created_at", iso_time_ms(m.created_ms)},
          {"links", {{"self", "/v1/windfields/" + id}}}};
}

std::string wind_field_document_text(const windfield_record& r) {
  const std::string id = wind_field_id_text(r.meta.id);
  nlohmann::json added = {{"id", id},
                          {"created_at", iso_time_ms(r.meta.created_ms)},
                          {"links", {{"self", "/v1/windfields/" + id}}}};
  std::string head = added.dump();  // {"created_at":...,"id":...,"links":{...}}
  const std::string& doc = r.document_json;
  const auto open = doc.find('{');
  if (open == std::string::npos) return head;  // not an object: never stored so
  const auto rest = doc.find_first_not_of(" \t\r\n", open + 1);
  head.pop_back();  // drop the closing brace
  if (rest == std::string::npos || doc[rest] == '}') return head + "}";
  // One allocation of the final size (the document may be ~10 MB).
  std::string out;
  out.reserve(head.size() + 1 + doc.size() - open - 1);
  out += head;
  out += ',';
  out.append(doc, open + 1, std::string::npos);
  return out;
}

std::shared_ptr<const std::string> shared_windfield_document(job_store& store, std::int64_t id) {
  if (!store.get_windfield(id, false)) return nullptr;
  struct slot {
    std::mutex loading;  // held while the first request reads the document
    std::weak_ptr<const std::string> body;
  };
  static std::mutex mutex;
  static std::map<std::pair<std::string, std::int64_t>, std::shared_ptr<slot>> slots;
  // `body` of every slot is read and written under `mutex` only.
  std::shared_ptr<slot> s;
  {
    std::lock_guard lock(mutex);
    for (auto it = slots.begin(); it != slots.end();)  // forget the fields nobody is reading
      it = it->second.use_count() == 1 && it->second->body.expired() ? slots.erase(it) : std::next(it);
    auto& entry = slots[{store.path(), id}];
    if (!entry) entry = std::make_shared<slot>();
    if (auto body = entry->body.lock()) return body;
    s = entry;
  }
  std::lock_guard loading(s->loading);
  {
    std::lock_guard lock(mutex);
    if (auto body = s->body.lock()) return body;
  }
  auto record = store.get_windfield(id, true);
  if (!record) return nullptr;
  auto body = std::make_shared<const std::string>(wind_field_document_text(*record));
  record.reset();
  std::lock_guard lock(mutex);
  s->body = body;
  return body;
}

contract::wind_field_resolver store_resolver(job_store& store, std::size_t* bytes) {
  return [&store, bytes](const std::string& id_text) -> std::optional<nlohmann::json> {
    auto id = parse_wind_field_id(id_text);
    if (!id) return std::nullopt;
    auto record = store.get_windfield(*id, true);
    if (!record) return std::nullopt;
    auto doc = nlohmann::json::parse(record->document_json, nullptr, false);
    if (doc.is_discarded()) return std::nullopt;
    if (bytes) *bytes += record->document_json.size();
    return doc;
  };
}

}  // namespace shearfoil::server
