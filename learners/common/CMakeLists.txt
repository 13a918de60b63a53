mimic_module(NAME mimic.learners.common
  INTERFACES common.cppm common-format.cppm common-stats.cppm common-config.cppm common-keys.cppm
             common-aliases.cppm
  SOURCES common-format.cpp common-stats.cpp common-config.cpp common-keys.cpp common-aliases.cpp
  DEPS mimic.core
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
