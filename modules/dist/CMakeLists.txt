mimic_module(NAME mimic.dist
  INTERFACES dist.cppm dist-gaussian.cppm dist-categorical.cppm
  SOURCES dist-gaussian.cpp dist-categorical.cpp
  DEPS mimic.core)
