mimic_module(NAME mimic.nn
  INTERFACES nn.cppm nn-params.cppm nn-init.cppm nn-kernels.cppm nn-mlp.cppm nn-layers.cppm
  SOURCES nn-params.cpp nn-init.cpp nn-kernels.cpp nn-mlp.cpp nn-layers.cpp
  DEPS mimic.core mimic.tensor mimic.autodiff)
