find_package(nlohmann_json 3.10 REQUIRED)
mimic_test(NAME test_checkpoint
  SOURCES test_tensor.cpp test_format.cpp test_corruption.cpp test_npz.cpp test_safetensors.cpp
  DEPS mimic.checkpoint mimic.core
  LIBS nlohmann_json::nlohmann_json)
