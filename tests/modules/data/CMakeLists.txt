find_package(nlohmann_json 3.10 REQUIRED)
# The tests forge foreign and broken HDF5 files with the C API directly, independently of
# mimic's own writer.
mimic_test(NAME test_data
  SOURCES test_dataset.cpp test_minari.cpp test_minari_broken.cpp test_d4rl.cpp test_npz_dataset.cpp test_io.cpp
  DEPS mimic.data mimic.checkpoint mimic.core
  LIBS PkgConfig::MIMIC_DATA_HDF5 nlohmann_json::nlohmann_json)
