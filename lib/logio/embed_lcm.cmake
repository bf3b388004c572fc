# cmake -DOUT=file.cc -DSOURCES="a.lcm;b.lcm" -P embed_lcm.cmake
# Writes the .lcm sources into a C++ table, so the binary decodes exactly the
# types it was built with.
set(body "// Generated from lcmtypes/*.lcm by lib/logio/embed_lcm.cmake; do not edit.\n")
string(APPEND body "#include \"lib/logio/lcm_schema.h\"\n\nnamespace samara::logio::internal {\n")
string(APPEND body "const EmbeddedLcmSource kEmbeddedLcmSources[] = {\n")
foreach(src ${SOURCES})
  file(READ ${src} text)
  get_filename_component(name ${src} NAME)
  string(FIND "${text}" ")lcm_source\"" bad)
  if(NOT bad EQUAL -1)
    message(FATAL_ERROR "${src} contains the raw-string delimiter")
  endif()
  string(APPEND body "    {\"${name}\", R\"lcm_source(${text})lcm_source\"},\n")
endforeach()
string(APPEND body "    {nullptr, nullptr}};\n}  // namespace samara::logio::internal\n")
file(WRITE ${OUT}.tmp "${body}")
file(COPY_FILE ${OUT}.tmp ${OUT} ONLY_IF_DIFFERENT)
