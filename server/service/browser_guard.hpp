// Browser safety: a page the user opens in a browser must not be able to
// drive the service on their machine (submit heavy jobs, cancel or delete
// jobs), nor read it through DNS rebinding.
//  - Host: the request's Host header names the server as its clients know it:
//    the bound address, a loopback name (localhost, 127.0.0.1, [::1]) when it
//    is bound to loopback, any IP literal when it is bound to all addresses,
//    or one of the configured public names (--public-name). Anything else is
//    403: a rebound DNS name (evil.example resolving to 127.0.0.1) carries
//    the attacker's name in Host.
//  - Origin: a mutating request (POST, PUT, PATCH, DELETE) whose Origin header
//    is present must come from the server's own origin (its host and port as
//    in Host, or a public name); "null" and every other origin are 403, and
//    so is Sec-Fetch-Site: cross-site. Requests without Origin (curl,
//    scripts, CI) are unaffected, whatever their Content-Type.
#pragma once

#include <httplib.h>

#include <optional>
#include <string>
#include <vector>

#include "service/problem.hpp"

namespace shearfoil::server {

struct browser_policy {
  std::string bind = "127.0.0.1";          // the address the server listens on
  std::vector<std::string> public_names;   // extra host names (lower case, no port)
};

// nullopt when the request may go on; otherwise the 403 to answer.
std::optional<problem> check_browser_request(const httplib::Request& req, const browser_policy& policy);

// "a, b,c" -> {"a", "b", "c"} (lower case, spaces trimmed, empties dropped).
std::vector<std::string> split_names(const std::string& list);

}  // namespace shearfoil::server
