# samara::ati_common — what both ATI paths share: the strict XML reader
# (pugixml underneath), unit names and factors, the tool transform.
add_library(samara_ati_common
  tool_transform.cc
  units.cc
  xml.cc
)
add_library(samara::ati_common ALIAS samara_ati_common)
target_link_libraries(samara_ati_common
  PUBLIC samara::common samara::driver_common Eigen3::Eigen
  PRIVATE pugixml::pugixml fmt::fmt)
