// Stored wind fields as the API shows them: their ids, the metadata
// a listing carries, and the resolver through which parse_case finds a
// `{"type": "stored", "id": ...}` field in the job store.
//
// Ids are "wf_<n>", n the row id of the windfields table (a sequence, as job
// ids are; the prefix keeps a field id from being mistaken for a job id).
// Documents are the contract's normalized form (parse_windfield /
// windfield_from_csv); the store keeps them as JSON text and they never change.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "contract/case_json.hpp"
#include "service/job_store.hpp"

namespace shearfoil::server {

std::string wind_field_id_text(std::int64_t id);                        // 7 -> "wf_7"
std::optional<std::int64_t> parse_wind_field_id(std::string_view text);  // "wf_7" -> 7; else nullopt

// The metadata columns of a normalized wind-field document (name, units, grid);
// nullopt when the document lacks one of them (which the contract never emits).
std::optional<windfield_meta> wind_field_meta_of(const nlohmann::json& normalized);

// {id, name, units{length, speed}, nx, nz, nodes, x0, z0, dx, dz, x_max, z_max,
//  created_at, links{self}}; positions in the field's own length unit.
nlohmann::json wind_field_meta_json(const windfield_meta& meta);

// The body of GET /v1/windfields/{id}: the stored document with id,
// created_at and links added, spliced as text (a 250000-node document is
// about 10 MB, which is not worth parsing to add three members).
std::string wind_field_document_text(const windfield_record& record);

// The body of GET /v1/windfields/{id} (wind_field_document_text) as one copy
// shared by all requests streaming it at the same time: the first reads it
// from the store, the others take the same string until the last response
// has been written (then it is freed). nullptr when there is no such field
// (asked of the store on every call, so a deleted field is 404 at once).
std::shared_ptr<const std::string> shared_windfield_document(job_store& store, std::int64_t id);

// A resolver reading the store: the stored document of an id, parsed, or
// nullopt for an unknown or malformed id. `bytes`, when given, accumulates the
// size of the documents it returned (a rough cost of the parsed case).
contract::wind_field_resolver store_resolver(job_store& store, std::size_t* bytes = nullptr);

}  // namespace shearfoil::server
