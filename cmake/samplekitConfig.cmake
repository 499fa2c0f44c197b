# samplekit's CMake package: find_package(samplekit) after scripts/install-c.sh PREFIX, with
# PREFIX on CMAKE_PREFIX_PATH. Defines samplekit::samplekit (the static library and the
# headers samplekit.h and samplekit.hpp) and samplekit::shared (the shared library).
get_filename_component(_samplekit_prefix "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET samplekit::samplekit)
  add_library(samplekit::samplekit STATIC IMPORTED)
  set_target_properties(samplekit::samplekit PROPERTIES
    IMPORTED_LOCATION "${_samplekit_prefix}/lib/libsamplekit_c.a"
    INTERFACE_INCLUDE_DIRECTORIES "${_samplekit_prefix}/include"
    INTERFACE_LINK_LIBRARIES "pthread;dl;m")
  add_library(samplekit::shared SHARED IMPORTED)
  set_target_properties(samplekit::shared PROPERTIES
    IMPORTED_LOCATION "${_samplekit_prefix}/lib/libsamplekit_c.so"
    INTERFACE_INCLUDE_DIRECTORIES "${_samplekit_prefix}/include")
endif()
set(samplekit_FOUND TRUE)
