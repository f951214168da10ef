// The stored wind-field routes: upload a field as JSON or CSV (POST
// /v1/windfields, body limit max_windfield_body), list them (GET, cursor
// pages as /v1/jobs) and read one back (GET /v1/windfields/{id}). A body that is not
// text at all is a 400 here; what it says about the grid is the contract's to
// judge (422, parse_windfield / windfield_from_csv). Representations: see
// stored_wind_fields.hpp.
#include <algorithm>
#include <cctype>

#include "contract/wind_field.hpp"
#include "service/api_support.hpp"
#include "service/http_routes.hpp"
#include "service/problem.hpp"
#include "service/stored_wind_fields.hpp"

namespace shearfoil::server {

using contract::parse_windfield;
using contract::parsed_windfield;
using contract::windfield_from_csv;
using httplib::Request;

namespace {

// The media type of the request without parameters, lower case ("" when absent).
std::string media_type(const Request& req) {
  std::string t = req.get_header_value("Content-Type");
  if (auto semi = t.find(';'); semi != std::string::npos) t.erase(semi);
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
  std::size_t start = t.find_first_not_of(" \t");
  t = start == std::string::npos ? std::string() : t.substr(start);
  for (auto& ch : t) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return t;
}

// Why a CSV body is not text at all (empty, NUL bytes, invalid UTF-8, an
// unterminated quoted field), answered 400; everything the body says about
// the grid is the contract's to judge (422).
std::optional<std::string> csv_syntax_error(std::string_view text) {
  if (text.find_first_not_of(" \t\r\n") == std::string_view::npos) return "the body is empty";
  std::size_t line = 1;
  bool quoted = false;
  std::size_t quote_line = 0;
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == 0) return "line " + std::to_string(line) + ": a NUL byte (not a text file?)";
    if (c < 0x80) {
      if (c == '\n') ++line;
      if (c == '"') {
        quoted = !quoted;  // a doubled quote toggles twice
        quote_line = line;
      }
      ++i;
      continue;
    }
    // One UTF-8 sequence: lead byte, then 1..3 continuation bytes.
    const int extra = (c & 0xE0) == 0xC0 ? 1 : (c & 0xF0) == 0xE0 ? 2 : (c & 0xF8) == 0xF0 ? 3 : -1;
    bool ok = extra > 0 && c != 0xC0 && c != 0xC1 && c <= 0xF4;
    for (int k = 1; ok && k <= extra; ++k)
      ok = i + k < text.size() && (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (!ok) return "line " + std::to_string(line) + ": not UTF-8 text";
    i += static_cast<std::size_t>(extra) + 1;
  }
  if (quoted) return "line " + std::to_string(quote_line) + ": a quoted field is not closed";
  return std::nullopt;
}

void post_wind_field(const route_call& call) {
  const auto& [c, req, res, _] = call;
  const std::string type = media_type(req);
  parsed_windfield parsed;
  if (type.empty() || type == "application/json" || type.ends_with("+json")) {
    auto doc = parse_body(req, res);
    if (!doc) return;
    parsed = parse_windfield(*doc);
  } else if (type == "text/csv" || type == "application/csv") {
    if (auto why = csv_syntax_error(req.body)) {
      write_problem(res, {400, "malformed-csv", "Malformed CSV", "the body is not CSV text: " + *why,
                          {{"errors", {{{"pointer", "/csv"}, {"message", *why}}}}}});
      return;
    }
    auto param = [&](const char* name) { return req.has_param(name) ? req.get_param_value(name) : std::string(); };
    parsed = windfield_from_csv(req.body, param("length"), param("speed"), param("name"));
  } else {
    write_problem(res, {415, "unsupported-media-type", "Unsupported Media Type",
                        "send a wind field as application/json or text/csv" +
                            (type.empty() ? std::string() : ", not " + type)});
    return;
  }
  if (!parsed.errors.empty() || parsed.normalized.is_null()) {
    auto errors = parsed.errors;
    if (errors.empty()) errors.push_back({"", "invalid wind field"});
    validation_problem(res, errors, "the wind field", "Invalid wind field");
    return;
  }
  auto meta = wind_field_meta_of(parsed.normalized);
  if (!meta) {
    write_problem(res, {500, "internal-error", "Internal error", "the normalized wind field lacks its grid"});
    return;
  }
  for (const char* added : {"id", "created_at", "links"}) parsed.normalized.erase(added);
  const auto stored = c.store.insert_windfield(
      *meta, parsed.normalized.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  res.set_header("Location", "/v1/windfields/" + wind_field_id_text(stored.id));
  send_json(res, 201, wind_field_meta_json(stored));
}

// Newest first in cursor pages, as GET /v1/jobs: {items, next_cursor} (and
// total); pass next_cursor back as ?cursor= for the next, older page.
void list_wind_fields(const route_call& call) {
  const auto& [c, req, res, _] = call;
  int limit = 50;
  if (req.has_param("limit")) {
    auto v = to_integer(req.get_param_value("limit"));
    if (!v || *v < 1 || *v > 200) return bad_parameter(res, "limit", "must be an integer 1..200");
    limit = static_cast<int>(*v);
  }
  std::optional<std::int64_t> before;
  if (req.has_param("cursor") && !req.get_param_value("cursor").empty()) {
    before = decode_cursor(req.get_param_value("cursor"));
    if (!before) return bad_parameter(res, "cursor", "is not a cursor this server issued");
  }
  auto page = c.store.list_windfields_before(limit, before);
  nlohmann::json items = nlohmann::json::array();
  for (auto& m : page.items) items.push_back(wind_field_meta_json(m));
  nlohmann::json body = {{"items", std::move(items)}, {"total", page.total}};
  if (page.next_before) body["next_cursor"] = encode_cursor(*page.next_before);
  send_json(res, 200, body);
}

// The body is streamed from one copy of the document shared by every request
// reading that field at the same time (shared_windfield_document), 64 KiB per
// write: 64 concurrent GETs of an 8.5 MB field hold one 8.5 MB copy, not 64.
void get_wind_field(const route_call& call) {
  const auto& [c, req, res, id_text] = call;
  auto id = parse_wind_field_id(id_text);
  std::shared_ptr<const std::string> body = id ? shared_windfield_document(c.store, *id) : nullptr;
  if (!body) {
    write_problem(res, {404, "windfield-not-found", "Wind field not found",
                        "no wind field with id '" + id_text + "'"});
    return;
  }
  res.status = 200;
  const std::size_t size = body->size();
  res.set_content_provider(size, "application/json",
                           [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                             constexpr std::size_t chunk = 64u << 10;
                             return sink.write(body->data() + offset, std::min(length, chunk));
                           });
}

// DELETE /v1/windfields/{id}: 204, 404, or 409 while queued or running jobs name it.
void delete_wind_field(const route_call& call) {
  const auto& [c, req, res, id_text] = call;
  auto id = parse_wind_field_id(id_text);
  auto outcome = id ? c.store.remove_windfield(*id) : windfield_remove_result{};
  switch (outcome.outcome) {
    case windfield_remove_result::not_found:
      write_problem(res, {404, "windfield-not-found", "Wind field not found",
                          "no wind field with id '" + id_text + "'"});
      return;
    case windfield_remove_result::in_use: {
      nlohmann::json jobs = nlohmann::json::array();
      std::string named;
      for (auto j : outcome.jobs) {
        jobs.push_back(std::to_string(j));
        named += (named.empty() ? "" : ", ") + std::to_string(j);
      }
      write_problem(res, {409, "windfield-in-use", "Wind field in use",
                          "wind field '" + id_text + "' is named by queued or running jobs (" + named +
                              (outcome.jobs.size() >= 10 ? ", ..." : "") +
                              "); cancel them or wait until they finish, then delete it",
                          {{"jobs", std::move(jobs)}}});
      return;
    }
    case windfield_remove_result::removed:
      res.status = 204;
      return;
  }
}

}  // namespace

std::vector<route> wind_field_routes() {
  return {
      {"/v1/windfields", {{"GET", list_wind_fields}, {"POST", post_wind_field}}, /*wind_field_upload=*/true},
      {"/v1/windfields/{id}", {{"GET", get_wind_field}, {"DELETE", delete_wind_field}}},
  };
}

}  // namespace shearfoil::server
