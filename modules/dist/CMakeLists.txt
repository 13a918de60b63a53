mimic_module(NAME mimic.dist
  INTERFACES dist.cppm dist-gaussian.cppm dist-categorical.cppm dist-tape.cppm
  SOURCES dist-gaussian.cpp dist-categorical.cpp dist-tape.cpp
  DEPS mimic.core mimic.autodiff)
