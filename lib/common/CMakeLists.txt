# samara::common — Status/Result, CSV tables, small shared utilities.
add_library(samara_common
  status.cc
  text.cc
  csv_reader.cc
  csv_writer.cc
  file_io.cc
  progress_line.cc
)
add_library(samara::common ALIAS samara_common)
target_include_directories(samara_common PUBLIC ${SAMARA_SOURCE_ROOT})
target_link_libraries(samara_common PUBLIC fmt::fmt)
