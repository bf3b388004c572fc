# LCM event logs and what is built on them. Four targets, each with the
# smallest set of dependencies:
#   samara::logio       event-log reader and writer (no LCM dependency)
#   samara::lcm_schema  the LCM type language parsed at run time: lcm-gen's
#                       fingerprints and a generic decoder; embeds lcmtypes/
#   samara::log_export  `samara export`: one CSV per channel
#   samara::logger      `samara log`: the recorder (LCM receive thread +
#                       writer thread)
add_library(samara_logio event_log.cc)
add_library(samara::logio ALIAS samara_logio)
target_link_libraries(samara_logio PUBLIC samara::common PRIVATE fmt::fmt)

file(GLOB SAMARA_LOGIO_LCM_SOURCES CONFIGURE_DEPENDS ${SAMARA_SOURCE_ROOT}/lcmtypes/*.lcm)
set(SAMARA_LOGIO_EMBEDDED ${CMAKE_CURRENT_BINARY_DIR}/samara_types_embedded.cc)
add_custom_command(
  OUTPUT ${SAMARA_LOGIO_EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${SAMARA_LOGIO_EMBEDDED} "-DSOURCES=${SAMARA_LOGIO_LCM_SOURCES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_lcm.cmake
  DEPENDS ${SAMARA_LOGIO_LCM_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_lcm.cmake
  COMMENT "Embedding lcmtypes/*.lcm for the log decoder"
  VERBATIM)
add_library(samara_lcm_schema lcm_schema.cc ${SAMARA_LOGIO_EMBEDDED})
add_library(samara::lcm_schema ALIAS samara_lcm_schema)
target_link_libraries(samara_lcm_schema PUBLIC samara::common PRIVATE fmt::fmt)

add_library(samara_log_export log_export.cc)
add_library(samara::log_export ALIAS samara_log_export)
target_link_libraries(samara_log_export PUBLIC samara::common samara::logio samara::lcm_schema
                      PRIVATE fmt::fmt)

# The logger records its build's revision in log_info_t (read-only git query).
execute_process(COMMAND git -C ${SAMARA_SOURCE_ROOT} rev-parse --short=12 HEAD
                OUTPUT_VARIABLE SAMARA_LOGGER_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT SAMARA_LOGGER_GIT_REVISION)
  set(SAMARA_LOGGER_GIT_REVISION unknown)
endif()
add_library(samara_logger logger.cc)
add_library(samara::logger ALIAS samara_logger)
target_link_libraries(samara_logger PUBLIC samara::common samara::logio samara::bus samara::lcm_schema
                      PRIVATE samara::lcmtypes fmt::fmt Threads::Threads)
target_compile_definitions(samara_logger PRIVATE
  SAMARA_LOGGER_VERSION="${PROJECT_VERSION}" SAMARA_LOGGER_GIT_REVISION="${SAMARA_LOGGER_GIT_REVISION}")
