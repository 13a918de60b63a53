mimic_module(NAME mimic.policies
  INTERFACES policies.cppm policies-spec.cppm policies-policy.cppm policies-kinds.cppm
  SOURCES policies-spec.cpp policies-policy.cpp policies-mlp.cpp policies-gaussian.cpp policies-autoregressive.cpp
  DEPS mimic.core mimic.nn mimic.dist
  PRIVATE_LIBS nlohmann_json::nlohmann_json)
