# samara::bus — typed LCM publish/subscribe. Used by drivers/runtime and the
# logging tools; never by lib/models or lib/sysid.
add_library(samara_bus lcm_bus.cc)
add_library(samara::bus ALIAS samara_bus)
target_link_libraries(samara_bus PUBLIC samara::common lcm::lcm)
