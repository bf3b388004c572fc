// The page and its scripts, embedded at build time (embed_web.cmake): the
// page is served by samara itself and works with no network, and what is
// served is exactly what was built.
#pragma once

#include <string_view>

namespace samara::dashboard {

struct WebAsset {
  const char* path;  // request path, e.g. "/assets/chart.umd.min.js"
  const char* content_type;
  const char* body;
  unsigned long size;
};

// The asset served at exactly `path`, or nullptr: no file system is ever
// consulted, so no path can reach outside this table.
const WebAsset* FindWebAsset(std::string_view path);

}  // namespace samara::dashboard
