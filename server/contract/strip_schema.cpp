// Build-time tool: writes a JSON Schema without its "description" texts and
// without whitespace, the copy the validator compiles (schema_check.cpp).
// The descriptions are for people (`shearfoil schema case`, /v1/schema/case,
// which serve the schema as written) and make up about half of the case
// schema's bytes; valijson ignores them but the JSON parser still reads them
// once per process, which is a fifth of a `shearfoil solve`.
// usage: shearfoil_strip_schema IN.json OUT.json
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

namespace {

// Removes every string-valued "description" member, at any depth (a property
// that is itself named "description" has an object schema as its value and
// stays).
void strip(nlohmann::json& node) {
  if (node.is_object()) {
    if (auto it = node.find("description"); it != node.end() && it->is_string()) node.erase(it);
    for (auto& [key, value] : node.items()) strip(value);
  } else if (node.is_array()) {
    for (auto& value : node) strip(value);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: shearfoil_strip_schema IN.json OUT.json\n";
    return 2;
  }
  std::ifstream in(argv[1], std::ios::binary);
  if (!in) {
    std::cerr << "shearfoil_strip_schema: cannot read " << argv[1] << "\n";
    return 1;
  }
  nlohmann::json schema;
  try {
    schema = nlohmann::json::parse(std::string(std::istreambuf_iterator<char>(in), {}));
  } catch (const nlohmann::json::exception& e) {
    std::cerr << "shearfoil_strip_schema: " << argv[1] << ": " << e.what() << "\n";
    return 1;
  }
  strip(schema);
  std::ofstream out(argv[2], std::ios::binary | std::ios::trunc);
  out << schema.dump();
  return out ? 0 : 1;
}
