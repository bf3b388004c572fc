# samara::dashboard — `samara dashboard` (and later `samara run --dashboard`):
# the rolling state fed by LCM or in-process, the live reduction, and the
# read-only HTTP/SSE server with its page embedded at build time.
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is a compiled library; its pkg-config file carries the
# feature macros (OpenSSL, zlib, brotli) its ABI was built with.
pkg_check_modules(CPP_HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
# Chart.js from Debian's libjs-chart.js, served by samara itself (no CDN).
find_file(SAMARA_CHARTJS chart.min.js PATHS /usr/share/javascript/chart.js NO_DEFAULT_PATH REQUIRED)

set(SAMARA_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web)
set(SAMARA_WEB_ASSETS
  "/|html|${SAMARA_WEB_DIR}/index.html"
  "/assets/dashboard.js|js|${SAMARA_WEB_DIR}/dashboard.js"
  "/assets/dashboard.css|css|${SAMARA_WEB_DIR}/dashboard.css"
  "/assets/chart.umd.min.js|js|${SAMARA_CHARTJS}")
set(SAMARA_WEB_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/web_assets_embedded.cc)
add_custom_command(
  OUTPUT ${SAMARA_WEB_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SAMARA_WEB_EMBEDDED} "-DASSETS=${SAMARA_WEB_ASSETS}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  DEPENDS ${SAMARA_WEB_DIR}/index.html ${SAMARA_WEB_DIR}/dashboard.js ${SAMARA_WEB_DIR}/dashboard.css
          ${SAMARA_CHARTJS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_web.cmake
  COMMENT "Embedding the dashboard page and Chart.js"
  VERBATIM)

add_library(samara_dashboard
  live_estimates.cc
  rig_geometry.cc
  dashboard_state.cc
  lcm_feed.cc
  dashboard_server.cc
  ${SAMARA_WEB_EMBEDDED})
add_library(samara::dashboard ALIAS samara_dashboard)
target_link_libraries(samara_dashboard
  PUBLIC samara::common samara::reduction samara::sysid samara::bus samara::lcmtypes
  PRIVATE samara::logger PkgConfig::CPP_HTTPLIB fmt::fmt nlohmann_json::nlohmann_json
          tomlplusplus::tomlplusplus Threads::Threads)
