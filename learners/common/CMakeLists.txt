mimic_module(NAME mimic.learners.common
  INTERFACES common.cppm common-format.cppm common-stats.cppm
  SOURCES common-format.cpp common-stats.cpp
  DEPS mimic.core)
