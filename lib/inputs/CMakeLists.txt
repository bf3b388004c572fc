# samara::inputs — the typed inputs of the identification and model
# commands: bench CSVs (points with their CSV lines, coefficients, wing
# geometry), the model JSON files, and the plausible range of every
# quantity. Knows nothing of the CLI, LCM or drivers.
add_library(samara_inputs
  bench_points.cc
  json_file.cc
  model_files.cc
  ranges.cc
  wing_geometry.cc
)
add_library(samara::inputs ALIAS samara_inputs)
target_link_libraries(samara_inputs
  PUBLIC samara::sysid samara::models samara::common nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt)
