find_package(nlohmann_json 3.10 REQUIRED)
mimic_test(NAME test_learners_cli
  SOURCES test_json.cpp test_files.cpp test_serve.cpp
  DEPS mimic.learners.cli mimic.envs.api mimic.core
  LIBS nlohmann_json::nlohmann_json)
