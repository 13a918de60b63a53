mimic_module(NAME mimic.nn
  INTERFACES nn.cppm nn-params.cppm nn-init.cppm nn-kernels.cppm nn-mlp.cppm
  SOURCES nn-params.cpp nn-init.cpp nn-kernels.cpp nn-mlp.cpp
  DEPS mimic.core mimic.tensor)
