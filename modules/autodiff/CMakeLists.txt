mimic_module(NAME mimic.autodiff
  INTERFACES autodiff.cppm autodiff-tape.cppm
  SOURCES autodiff-tape.cpp autodiff-ops.cpp autodiff-composite.cpp autodiff-backward.cpp
  DEPS mimic.tensor mimic.core)
