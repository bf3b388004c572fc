# samara::campaign — campaign plans (datasets/plans/README.md): parse,
# validate whole (file:line:column), expand to runs, and the resolved
# self-contained plan text the logs carry. Pure: toml++ and lib/common.
add_library(samara_campaign plan.cc log_name.cc)
add_library(samara::campaign ALIAS samara_campaign)
target_link_libraries(samara_campaign PUBLIC samara::common PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
