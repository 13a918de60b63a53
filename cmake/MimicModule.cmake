# mimic_module(NAME <dotted.name> [INTERFACES <.cppm>...] [SOURCES <.cpp>...]
#              [DEPS <mimic.module>...] [LIBS <target>...] [PRIVATE_LIBS <target>...])
#
# Declares one module as one static library target named after the module (mimic.core ->
# mimic_core). INTERFACES are the primary interface and its partitions (a CXX_MODULES file set),
# SOURCES the implementation units. DEPS are other mimic modules, LIBS/PRIVATE_LIBS other targets.
# Unknown or missing arguments are errors, so a typo never silently drops a dependency.
set(MIMIC_WARNINGS -Wall -Wextra -Wshadow -Werror -Wno-psabi)

function(mimic_target_name out dotted)
  string(REPLACE "." "_" name "${dotted}")
  set(${out} "${name}" PARENT_SCOPE)
endfunction()

function(mimic_module)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "NAME" "INTERFACES;SOURCES;DEPS;LIBS;PRIVATE_LIBS")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "mimic_module: unknown arguments '${arg_UNPARSED_ARGUMENTS}'")
  endif()
  if(arg_KEYWORDS_MISSING_VALUES)
    message(FATAL_ERROR "mimic_module(${arg_NAME}): no value for ${arg_KEYWORDS_MISSING_VALUES}")
  endif()
  if(NOT arg_NAME OR NOT arg_NAME MATCHES "^mimic(\\.[a-z0-9_]+)+$")
    message(FATAL_ERROR "mimic_module: NAME must be a dotted mimic module name, got '${arg_NAME}'")
  endif()
  if(NOT arg_INTERFACES)
    message(FATAL_ERROR "mimic_module(${arg_NAME}): INTERFACES is required")
  endif()
  mimic_target_name(target "${arg_NAME}")
  add_library(${target} STATIC)
  add_library(mimic::${target} ALIAS ${target})
  target_sources(${target}
    PUBLIC FILE_SET CXX_MODULES BASE_DIRS ${CMAKE_CURRENT_SOURCE_DIR} FILES ${arg_INTERFACES}
    PRIVATE ${arg_SOURCES})
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_compile_options(${target} PRIVATE ${MIMIC_WARNINGS})
  target_compile_options(${target} PRIVATE ${MIMIC_ISA_FLAGS})
  foreach(dep IN LISTS arg_DEPS)
    mimic_target_name(dep_target "${dep}")
    target_link_libraries(${target} PUBLIC ${dep_target})
  endforeach()
  target_link_libraries(${target} PUBLIC ${arg_LIBS} PRIVATE ${arg_PRIVATE_LIBS})
  set_property(GLOBAL APPEND PROPERTY MIMIC_MODULE_TARGETS ${target})
endfunction()

# mimic_test(NAME <exe> SOURCES <.cpp>... DEPS <mimic.module>... [LIBS <target>...] [LABELS <label>...])
#
# One GoogleTest executable per module. Every test case becomes its own ctest entry with the
# given labels (default: unit). WORKING_DIRECTORY is the build dir; testdata paths come from
# the MIMIC_TESTDATA compile definition.
function(mimic_test)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "NAME;TIMEOUT" "SOURCES;DEPS;LIBS;LABELS")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "mimic_test: unknown arguments '${arg_UNPARSED_ARGUMENTS}'")
  endif()
  if(NOT arg_NAME OR NOT arg_SOURCES)
    message(FATAL_ERROR "mimic_test: NAME and SOURCES are required")
  endif()
  if(NOT arg_LABELS)
    set(arg_LABELS unit)
  endif()
  if(NOT arg_TIMEOUT)
    set(arg_TIMEOUT 600)
  endif()
  add_executable(${arg_NAME} ${arg_SOURCES})
  target_compile_options(${arg_NAME} PRIVATE ${MIMIC_WARNINGS} ${MIMIC_ISA_FLAGS})
  target_compile_definitions(${arg_NAME} PRIVATE
    MIMIC_TESTDATA="${PROJECT_SOURCE_DIR}/tests/testdata"
    MIMIC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  foreach(dep IN LISTS arg_DEPS)
    mimic_target_name(dep_target "${dep}")
    target_link_libraries(${arg_NAME} PRIVATE ${dep_target})
  endforeach()
  target_link_libraries(${arg_NAME} PRIVATE ${arg_LIBS} GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${arg_NAME} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${arg_LABELS}" TIMEOUT ${arg_TIMEOUT})
endfunction()
