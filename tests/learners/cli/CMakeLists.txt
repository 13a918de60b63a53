find_package(nlohmann_json 3.10 REQUIRED)
set(_cli_tests test_json.cpp test_files.cpp test_progress.cpp test_serve.cpp test_cli_binary.cpp test_cli_render.cpp)
set(_cli_test_deps mimic.learners.cli mimic.envs.registry mimic.envs.api mimic.core)
if(TARGET mimic_data)
  list(APPEND _cli_tests test_record.cpp)
  list(APPEND _cli_test_deps mimic.data)
endif()
if(TARGET mimic_policies)
  list(APPEND _cli_tests test_cli_render_policy.cpp)
  list(APPEND _cli_test_deps mimic.policies)
endif()
mimic_test(NAME test_learners_cli
  SOURCES ${_cli_tests}
  DEPS ${_cli_test_deps}
  LIBS nlohmann_json::nlohmann_json)
# The binary tests run build/mimic itself.
add_dependencies(test_learners_cli mimic)

# The dependency-free Python client drives `mimic serve` for every env of the build (exit 77,
# reported as skipped, while no env module is built). Skipped cleanly without python3.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME serve_python_client
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/serve_client.py --mimic $<TARGET_FILE:mimic> --self-test)
  set_tests_properties(serve_python_client PROPERTIES LABELS unit SKIP_RETURN_CODE 77 TIMEOUT 300)
endif()

# export / plot / sweep / resume through the built binary (their own executable).
# eval through the binary too (the route split of pointmaze-course evaluations).
mimic_test(NAME test_learners_cli_extras SOURCES test_cli_export.cpp test_cli_plot.cpp test_cli_sweep.cpp test_cli_resume.cpp test_cli_diffusion.cpp test_cli_eval.cpp DEPS mimic.checkpoint mimic.core)
add_dependencies(test_learners_cli_extras mimic)

# Progress on stderr (plain and on a pseudo-terminal), --video and --preset handout, through the binary.
mimic_test(NAME test_learners_cli_train SOURCES test_cli_progress.cpp test_cli_video.cpp DEPS mimic.core)
add_dependencies(test_learners_cli_train mimic)
