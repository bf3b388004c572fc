# Tests of lib/replay. The legacy run marker (types/) is generated with
# lcm-gen, so the reader's own fingerprint of that layout is checked
# against lcm-gen's.
set(SAMARA_REPLAY_TEST_LCM ${CMAKE_CURRENT_SOURCE_DIR}/types/legacy_run_marker.lcm
                           ${CMAKE_CURRENT_SOURCE_DIR}/types/legacy_run_marker_v2.lcm)
set(SAMARA_REPLAY_TEST_GEN ${CMAKE_CURRENT_BINARY_DIR}/gen)
add_custom_command(
  OUTPUT ${SAMARA_REPLAY_TEST_GEN}/samara_legacy/run_marker_t.hpp
         ${SAMARA_REPLAY_TEST_GEN}/samara_legacy_v2/run_marker_t.hpp
  COMMAND ${CMAKE_COMMAND} -E make_directory ${SAMARA_REPLAY_TEST_GEN}
  COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-hpath ${SAMARA_REPLAY_TEST_GEN} ${SAMARA_REPLAY_TEST_LCM}
  DEPENDS ${SAMARA_REPLAY_TEST_LCM}
  VERBATIM)
add_custom_target(samara_replay_test_types DEPENDS ${SAMARA_REPLAY_TEST_GEN}/samara_legacy/run_marker_t.hpp
                                                   ${SAMARA_REPLAY_TEST_GEN}/samara_legacy_v2/run_marker_t.hpp)

samara_add_test(recorded_run_test SOURCES recorded_run_test.cc
  LIBS samara::replay samara::lcmtypes)
add_dependencies(recorded_run_test samara_replay_test_types)
target_include_directories(recorded_run_test PRIVATE ${SAMARA_REPLAY_TEST_GEN})
samara_add_test(log_reduction_test SOURCES log_reduction_test.cc
  LIBS samara::replay samara::lcmtypes samara::common)
samara_add_test(pipeline_test SOURCES pipeline_test.cc LIBS samara::replay)
samara_add_test(se_targets_test SOURCES se_targets_test.cc LIBS samara::replay)
