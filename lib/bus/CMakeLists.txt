# samara::bus — typed LCM publish/subscribe. Used by drivers/runtime and the
# logging tools; never by lib/models or lib/sysid.
add_library(samara_bus lcm_bus.cc)
add_library(samara::bus ALIAS samara_bus)
target_link_libraries(samara_bus PUBLIC samara::common lcm::lcm)

# Authenticated commands: HMAC-SHA256 from libsodium over LCM encodings.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
add_library(samara_command_auth command_auth.cc)
add_library(samara::command_auth ALIAS samara_command_auth)
target_link_libraries(samara_command_auth PUBLIC samara::common PRIVATE PkgConfig::SODIUM)
