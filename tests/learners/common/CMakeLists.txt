mimic_test(NAME test_learners_common SOURCES test_format.cpp test_stats.cpp test_config.cpp test_aliases.cpp
  DEPS mimic.learners.common)
