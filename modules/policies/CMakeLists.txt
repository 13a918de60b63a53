mimic_module(NAME mimic.policies
  INTERFACES policies.cppm policies-spec.cppm policies-policy.cppm policies-kinds.cppm policies-io.cppm
  SOURCES policies-spec.cpp policies-policy.cpp policies-mlp.cpp policies-gaussian.cpp policies-autoregressive.cpp
          policies-io.cpp
  DEPS mimic.core mimic.nn mimic.dist mimic.checkpoint
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
include(${CMAKE_CURRENT_SOURCE_DIR}/policies-diffusion.cmake)
