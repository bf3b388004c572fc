samara_add_test(ati_common_test SOURCES xml_test.cc tool_transform_test.cc units_test.cc
  LIBS samara::ati_common)
