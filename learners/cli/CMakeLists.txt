# mimic.learners.cli: the testable parts of the `mimic` binary (command table, atomic output,
# JSON writer, serve protocol) — and the binary itself, built as build/mimic.
find_package(CLI11 CONFIG QUIET)
find_package(nlohmann_json 3.10 REQUIRED)

# The dataset tools (collect/replay recording, partition :record) join once mimic.data is built.
set(_cli_interfaces cli.cppm cli-command.cppm cli-files.cppm cli-json.cppm cli-progress.cppm cli-serve.cppm cli-setup.cppm)
set(_cli_sources cli-command.cpp cli-files.cpp cli-json.cpp cli-progress.cpp cli-serve.cpp cli-setup.cpp)
set(_cli_deps mimic.core mimic.envs.api mimic.envs.registry)
if(TARGET mimic_data)
  list(APPEND _cli_interfaces cli-record.cppm)
  list(APPEND _cli_sources cli-record.cpp)
  list(APPEND _cli_deps mimic.data)
endif()
# Evaluation videos (partition :video, `--video`) join once the renderer and the policies are built.
if(TARGET mimic_envs_render AND TARGET mimic_policies)
  list(APPEND _cli_interfaces cli-video.cppm)
  list(APPEND _cli_sources cli-video.cpp)
  list(APPEND _cli_deps mimic.envs.render mimic.policies)
endif()
# The policy-backed Expert of render/serve and checkpoint metadata (partition :actor) join once
# the policies are built.
if(TARGET mimic_policies)
  list(APPEND _cli_interfaces cli-actor.cppm)
  list(APPEND _cli_sources cli-actor.cpp)
  list(APPEND _cli_deps mimic.checkpoint mimic.policies)
endif()
# A training run's config, folder and periodic evaluation (partitions :run_config, :run_folder,
# :monitor; used by `mimic train` / `mimic main`) join once the learners and their plots are built.
if(TARGET mimic_learners_common AND TARGET mimic_learners_plot)
  list(APPEND _cli_interfaces cli-run_config.cppm cli-run_folder.cppm cli-monitor.cppm)
  list(APPEND _cli_sources cli-run_config.cpp cli-run_folder.cpp cli-monitor.cpp)
  list(APPEND _cli_deps mimic.nn mimic.policies mimic.learners.common mimic.learners.plot)
endif()
mimic_module(NAME mimic.learners.cli
  INTERFACES ${_cli_interfaces}
  SOURCES ${_cli_sources}
  DEPS ${_cli_deps}
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
if(TARGET mimic_data)
  target_compile_definitions(mimic_learners_cli PUBLIC MIMIC_CLI_HAVE_DATA)
endif()
if(TARGET mimic_envs_render AND TARGET mimic_policies)
  target_compile_definitions(mimic_learners_cli PUBLIC MIMIC_CLI_HAVE_VIDEO)
endif()
if(TARGET mimic_learners_common AND TARGET mimic_learners_plot)
  target_compile_definitions(mimic_learners_cli PUBLIC MIMIC_CLI_HAVE_TRAINING)
endif()
if(TARGET mimic_policies)
  target_compile_definitions(mimic_learners_cli PUBLIC MIMIC_CLI_HAVE_ACTOR)
endif()

# One cmd-<name>.cpp per subcommand; each registers itself, so a new subcommand is a new file and
# no list here changes. A command's helper sources are the <name>-*.cpp files beside it (e.g.
# train-run.cpp, sweep-pool.cpp). Dependencies are read from the files' own
# `import mimic.<module>;` lines: a command joins the binary once every module it imports is built.
file(GLOB _cmd_files CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cmd-*.cpp")
set(_cmd_sources)
set(_cmd_libs mimic_learners_cli)
foreach(cmd_file IN LISTS _cmd_files)
  get_filename_component(_cmd "${cmd_file}" NAME_WE)
  string(REGEX REPLACE "^cmd-" "" _cmd "${_cmd}")
  file(GLOB _helpers CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${_cmd}-*.cpp")
  set(_imports)
  foreach(f IN LISTS cmd_file _helpers)
    file(STRINGS "${f}" _file_imports REGEX "^import mimic(\\.[a-z0-9_]+)+;")
    list(APPEND _imports ${_file_imports})
  endforeach()
  set(_ok TRUE)
  set(_libs)
  # file(STRINGS) splits at the ';' of each line, so the items are "import mimic.x" (and "").
  foreach(line IN LISTS _imports)
    if(NOT line MATCHES "^import (mimic[a-z0-9_.]*)")
      continue()
    endif()
    string(REPLACE "." "_" _target "${CMAKE_MATCH_1}")
    if(TARGET ${_target})
      list(APPEND _libs ${_target})
    else()
      set(_ok FALSE)
    endif()
  endforeach()
  if(_ok)
    list(APPEND _cmd_sources "${cmd_file}" ${_helpers})
    list(APPEND _cmd_libs ${_libs})
  else()
    get_filename_component(_name "${cmd_file}" NAME)
    message(STATUS "mimic: ${_name} waits for a module that is not built yet")
  endif()
endforeach()
list(REMOVE_DUPLICATES _cmd_libs)

add_executable(mimic main.cpp ${_cmd_sources})
target_compile_options(mimic PRIVATE ${MIMIC_WARNINGS} ${MIMIC_ISA_FLAGS})
target_link_libraries(mimic PRIVATE ${_cmd_libs})
# Every env of the build (the registry's entries come from object files: see REGISTER).
mimic_link_registered(mimic ${_cli_deps})
if(TARGET CLI11::CLI11)
  target_link_libraries(mimic PRIVATE CLI11::CLI11)
endif()
# Where a user finds it: build/mimic (README).
set_target_properties(mimic PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
