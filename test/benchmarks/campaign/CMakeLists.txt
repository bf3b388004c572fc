# bench_campaign: the full simulated wing campaign (and the tare, motor and
# propeller campaigns) through `samara run --time-scale 0`: rig s per wall s
# and messages lost (a timing harness, not run by ctest;
# scripts/bench-campaign.sh runs it).
add_executable(bench_campaign bench_campaign.cc)
target_link_libraries(bench_campaign PRIVATE samara::test_support CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
add_dependencies(bench_campaign samara)
