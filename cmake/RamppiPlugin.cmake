# ramppi_add_plugin(<name> SOURCES <files...>)
#
# Builds one plugin shared library, `ramppi_<name>.so`, the file the host looks for when a
# config names plugin "<name>". In-tree the library lands in the build tree's plugins/
# folder; out of tree it lands in the caller's binary folder unless OUTPUT_DIRECTORY says.
function(ramppi_add_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIRECTORY" "SOURCES" ${ARGN})
  set(target ramppi_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ramppi::sdk)
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ramppi_${name}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  if(ARG_OUTPUT_DIRECTORY)
    set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${ARG_OUTPUT_DIRECTORY})
  endif()
endfunction()
