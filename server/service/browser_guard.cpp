// Host and Origin checks (see browser_guard.hpp).
#include "service/browser_guard.hpp"

#include <algorithm>
#include <arpa/inet.h>
#include <cctype>

namespace shearfoil::server {

namespace {

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// "host:port", "[v6]:port", "host" -> host (lower case, brackets removed).
std::string host_part(const std::string& authority) {
  std::string a = lower(authority);
  if (!a.empty() && a.front() == '[') {
    const auto close = a.find(']');
    return close == std::string::npos ? a : a.substr(1, close - 1);
  }
  const auto colon = a.find(':');
  return colon == std::string::npos ? a : a.substr(0, colon);
}

bool is_ip_literal(const std::string& h) {
  unsigned char buf[16];
  return ::inet_pton(AF_INET, h.c_str(), buf) == 1 || ::inet_pton(AF_INET6, h.c_str(), buf) == 1;
}

bool is_loopback_name(const std::string& h) {
  return h == "localhost" || h == "::1" || h.rfind("127.", 0) == 0;
}

bool allowed_host(const std::string& host, const browser_policy& p) {
  const std::string bind = lower(p.bind);
  if (host == bind) return true;
  if (std::find(p.public_names.begin(), p.public_names.end(), host) != p.public_names.end()) return true;
  const bool bound_loopback = is_loopback_name(bind);
  const bool bound_all = bind == "0.0.0.0" || bind == "::" || bind.empty();
  if ((bound_loopback || bound_all) && is_loopback_name(host)) return true;
  if (bound_all && is_ip_literal(host)) return true;
  return false;
}

std::string printable(const std::string& s) {
  std::string out;
  for (char ch : s.substr(0, 100)) out += (ch >= 0x20 && ch < 0x7f && ch != '"' && ch != '\\') ? ch : '?';
  return s.size() > 100 ? out + "..." : out;
}

}  // namespace

std::vector<std::string> split_names(const std::string& list) {
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    while (!cur.empty() && cur.back() == ' ') cur.pop_back();
    std::size_t a = 0;
    while (a < cur.size() && cur[a] == ' ') ++a;
    if (a < cur.size()) out.push_back(lower(cur.substr(a)));
    cur.clear();
  };
  for (char ch : list) {
    if (ch == ',') flush();
    else cur += ch;
  }
  flush();
  return out;
}

std::optional<problem> check_browser_request(const httplib::Request& req, const browser_policy& policy) {
  if (req.has_header("Host")) {
    const std::string host = host_part(req.get_header_value("Host"));
    if (!allowed_host(host, policy))
      return problem{403, "host-not-allowed", "Host not allowed",
                     "Host '" + printable(host) + "' is not a name of this server; add it with --public-name "
                     "(SHEARFOIL_PUBLIC_NAMES) if clients reach the server by it"};
  }
  const bool mutating = req.method == "POST" || req.method == "PUT" || req.method == "PATCH" || req.method == "DELETE";
  if (!mutating) return std::nullopt;
  if (lower(req.get_header_value("Sec-Fetch-Site")) == "cross-site")
    return problem{403, "cross-origin", "Cross-origin request refused",
                   "a page of another site may not send " + req.method + " requests to this server"};
  if (!req.has_header("Origin")) return std::nullopt;
  const std::string origin = lower(req.get_header_value("Origin"));
  bool same = false;
  for (const char* scheme : {"http://", "https://"}) {
    if (origin.rfind(scheme, 0) != 0) continue;
    std::string authority = origin.substr(std::char_traits<char>::length(scheme));
    if (auto slash = authority.find('/'); slash != std::string::npos) authority.resize(slash);
    const std::string own = lower(req.get_header_value("Host"));
    same = (!own.empty() && authority == own) ||
           std::find(policy.public_names.begin(), policy.public_names.end(), host_part(authority)) !=
               policy.public_names.end();
  }
  if (same) return std::nullopt;
  return problem{403, "cross-origin", "Cross-origin request refused",
                 "Origin '" + printable(origin) + "' is not this server's own; a page of another site may not send " +
                     req.method + " requests here (scripts and curl send no Origin)"};
}

}  // namespace shearfoil::server
