mimic_module(NAME mimic.learners.common
  INTERFACES common.cppm common-format.cppm common-stats.cppm common-config.cppm
  SOURCES common-format.cpp common-stats.cpp common-config.cpp
  DEPS mimic.core
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
