# mimic_module(NAME <dotted.name> [INTERFACES <.cppm>...] [SOURCES <.cpp>...]
#              [DEPS <mimic.module>...] [LIBS <target>...] [PRIVATE_LIBS <target>...]
#              [REGISTER <.cpp>...])
#
# Declares one module as one static library target named after the module (mimic.core ->
# mimic_core). INTERFACES are the primary interface and its partitions (a CXX_MODULES file set),
# SOURCES the implementation units. DEPS are other mimic modules, LIBS/PRIVATE_LIBS other targets.
# Unknown or missing arguments are errors, so a typo never silently drops a dependency.
#
# REGISTER names the module's registration units: ordinary source files whose namespace-scope
# constants add the module's entries to a registry at static initialisation (an env folder's
# names, factories and hooks; see mimic.envs.registry's :plugin partition). A linker copies an
# archive member only when something refers to it, and nothing refers to a self-registering
# constant, so these units are not put in the module's static library: they are compiled into
# the OBJECT library mimic_<layer>_all of the module's layer (mimic.envs.reacher -> mimic_envs_all),
# whose object files reach every link that names it. Executables that need the registered
# entries link it directly (object files do not travel through a static library); mimic_test
# and mimic_bench do so for every test or benchmark that lists mimic.envs.registry.
set(MIMIC_WARNINGS -Wall -Wextra -Wshadow -Werror -Wno-psabi)

function(mimic_target_name out dotted)
  string(REPLACE "." "_" name "${dotted}")
  set(${out} "${name}" PARENT_SCOPE)
endfunction()

function(mimic_module)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "NAME" "INTERFACES;SOURCES;DEPS;LIBS;PRIVATE_LIBS;REGISTER")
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
  if(arg_REGISTER)
    _mimic_register(${target} "${arg_NAME}" ${arg_REGISTER})
  endif()
endfunction()

# Compiles `sources` (paths relative to the calling folder) into mimic_<layer>_all, creating it on
# first use, and records `name` in the global property MIMIC_REGISTERED_<layer>.
function(_mimic_register target name)
  string(REGEX MATCH "^mimic\\.([a-z0-9_]+)\\." _ "${name}")
  set(layer "${CMAKE_MATCH_1}")
  set(all mimic_${layer}_all)
  if(NOT TARGET ${all})
    add_library(${all} OBJECT)
    add_library(mimic::${all} ALIAS ${all})
    target_compile_features(${all} PUBLIC cxx_std_20)
    target_compile_options(${all} PRIVATE ${MIMIC_WARNINGS} ${MIMIC_ISA_FLAGS})
    # Registration units may name files that ship in the repository (the course's test data).
    target_compile_definitions(${all} PRIVATE MIMIC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  endif()
  set(abs)
  foreach(source IN LISTS ARGN)
    get_filename_component(path "${source}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND abs "${path}")
  endforeach()
  target_sources(${all} PRIVATE ${abs})
  # The units import the module and what they plug it into (the registry): read from their
  # import lines (mimic_imported_modules, cmake/MimicLayers.cmake).
  mimic_imported_modules(imported ${abs})
  set(libs ${target})
  foreach(module IN LISTS imported)
    mimic_target_name(lib "${module}")
    list(APPEND libs ${lib})
  endforeach()
  list(REMOVE_DUPLICATES libs)
  target_link_libraries(${all} PUBLIC ${libs})
  set_property(GLOBAL APPEND PROPERTY MIMIC_REGISTERED_${layer} "${name}")
endfunction()

# mimic_link_registered(<executable> <mimic.module>...)
#
# Links mimic_<layer>_all (every registered entry of that layer, see REGISTER) into an executable
# whose modules include the layer's registry: a test of mimic.envs.registry, or of anything that
# names envs by string, sees every env of the build.
function(mimic_link_registered exe)
  if("mimic.envs.registry" IN_LIST ARGN)
    target_link_libraries(${exe} PRIVATE mimic_envs_all)
  endif()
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
  mimic_link_registered(${arg_NAME} ${arg_DEPS})
  gtest_discover_tests(${arg_NAME} DISCOVERY_MODE PRE_TEST
    PROPERTIES LABELS "${arg_LABELS}" TIMEOUT ${arg_TIMEOUT})
endfunction()
