// A small XML 1.0 well-formedness checker for the SVG tests: one root element,
// balanced and properly nested tags, quoted attributes without duplicates,
// only the predefined or numeric entities, no raw '<' or '&' in text. It also
// returns the elements (name, attributes, direct text, parent) so that tests
// can look inside the document. No DTDs, comments or CDATA (the SVG we write
// has none; meeting one is reported as an error).
#pragma once

#include <cctype>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace shearfoil::server::testing {

struct xml_element {
  std::string name;
  std::map<std::string, std::string> attributes;
  std::string text;
  int parent = -1;
};

struct xml_document {
  std::vector<xml_element> elements;  // document order; [0] is the root
  std::string error;                  // empty when well-formed
};

inline xml_document parse_xml(const std::string& s) {
  xml_document doc;
  std::size_t i = 0;
  auto fail = [&](const std::string& why) {
    doc.error = why + " at offset " + std::to_string(i);
    return doc;
  };
  auto name_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.'; };
  auto entity_ok = [&](std::size_t at) -> std::size_t {  // returns length or 0
    static const char* named[] = {"&amp;", "&lt;", "&gt;", "&quot;", "&apos;"};
    for (const char* n : named)
      if (s.compare(at, std::char_traits<char>::length(n), n) == 0) return std::char_traits<char>::length(n);
    if (s.compare(at, 2, "&#") == 0) {
      std::size_t j = at + 2;
      bool hex = j < s.size() && s[j] == 'x';
      if (hex) ++j;
      std::size_t digits = 0;
      while (j < s.size() && (hex ? std::isxdigit(static_cast<unsigned char>(s[j])) : std::isdigit(static_cast<unsigned char>(s[j])))) {
        ++j;
        ++digits;
      }
      if (digits && j < s.size() && s[j] == ';') return j + 1 - at;
    }
    return 0;
  };
  if (s.compare(0, 5, "<?xml") == 0) {
    auto end = s.find("?>");
    if (end == std::string::npos) return fail("unterminated XML declaration");
    i = end + 2;
  }
  std::vector<int> open;
  bool root_seen = false;
  while (i < s.size()) {
    if (s[i] == '<') {
      if (s.compare(i, 4, "<!--") == 0 || s.compare(i, 2, "<!") == 0 || s.compare(i, 2, "<?") == 0)
        return fail("comments, DTDs and processing instructions are not expected");
      if (s.compare(i, 2, "</") == 0) {
        std::size_t j = i + 2, start = j;
        while (j < s.size() && name_char(s[j])) ++j;
        std::string name = s.substr(start, j - start);
        while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
        if (j >= s.size() || s[j] != '>') return fail("bad end tag");
        if (open.empty() || doc.elements[open.back()].name != name) return fail("mismatched end tag </" + name + ">");
        open.pop_back();
        i = j + 1;
        continue;
      }
      std::size_t j = i + 1, start = j;
      while (j < s.size() && name_char(s[j])) ++j;
      if (j == start) return fail("empty tag name");
      if (open.empty() && root_seen) return fail("more than one root element");
      xml_element e;
      e.name = s.substr(start, j - start);
      e.parent = open.empty() ? -1 : open.back();
      for (;;) {
        while (j < s.size() && std::isspace(static_cast<unsigned char>(s[j]))) ++j;
        if (j >= s.size()) return fail("unterminated tag");
        if (s[j] == '>' || s.compare(j, 2, "/>") == 0) break;
        std::size_t a = j;
        while (j < s.size() && name_char(s[j])) ++j;
        if (a == j) return fail("bad attribute name");
        std::string attr = s.substr(a, j - a);
        if (j >= s.size() || s[j] != '=') return fail("attribute without value");
        ++j;
        if (j >= s.size() || (s[j] != '"' && s[j] != '\'')) return fail("unquoted attribute");
        char q = s[j++];
        std::string value;
        while (j < s.size() && s[j] != q) {
          if (s[j] == '<') return fail("'<' in attribute value");
          if (s[j] == '&') {
            auto n = entity_ok(j);
            if (!n) return fail("bad entity in attribute");
            value += s.substr(j, n);
            j += n;
            continue;
          }
          value += s[j++];
        }
        if (j >= s.size()) return fail("unterminated attribute value");
        ++j;
        if (e.attributes.count(attr)) return fail("duplicate attribute " + attr);
        e.attributes[attr] = value;
      }
      doc.elements.push_back(e);
      root_seen = true;
      const int index = static_cast<int>(doc.elements.size()) - 1;
      if (s[j] == '>') {
        open.push_back(index);
        i = j + 1;
      } else {
        i = j + 2;
      }
      continue;
    }
    if (s[i] == '&') {
      auto n = entity_ok(i);
      if (!n) return fail("bad entity in text");
      if (!open.empty()) doc.elements[open.back()].text += s.substr(i, n);
      i += n;
      continue;
    }
    if (open.empty() && !std::isspace(static_cast<unsigned char>(s[i]))) return fail("text outside the root element");
    if (!open.empty()) doc.elements[open.back()].text += s[i];
    ++i;
  }
  if (!open.empty()) return fail("unclosed element <" + doc.elements[open.back()].name + ">");
  if (!root_seen) return fail("no root element");
  return doc;
}

}  // namespace shearfoil::server::testing
