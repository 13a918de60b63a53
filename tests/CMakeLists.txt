include(GoogleTest)
# One folder per module, mirroring the source tree; a folder joins once it has a CMakeLists.txt.
foreach(layer IN LISTS MIMIC_LAYERS)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${layer}/CMakeLists.txt")
    add_subdirectory(${layer})
  endif()
endforeach()
