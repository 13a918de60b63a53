mimic_module(NAME mimic.core
  INTERFACES core.cppm core-error.cppm core-check.cppm core-rng.cppm core-hash.cppm core-threads.cppm
  SOURCES core-error.cpp core-check.cpp core-rng.cpp core-hash.cpp core-threads.cpp)
