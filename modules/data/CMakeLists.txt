# HDF5 (Debian's serial libhdf5-dev, with the deflate filter D4RL files need) and nlohmann-json
# are used only inside this module's implementation; no H5 type is exported.
find_package(nlohmann_json 3.10 REQUIRED)
pkg_check_modules(MIMIC_DATA_HDF5 REQUIRED IMPORTED_TARGET GLOBAL hdf5)

mimic_module(NAME mimic.data
  INTERFACES data.cppm data-dataset.cppm data-stats.cppm data-minari.cppm data-d4rl.cppm data-npz.cppm
             data-io.cppm data-h5.cppm data-pyjson.cppm
  SOURCES data-dataset.cpp data-stats.cpp data-h5.cpp data-h5-attr.cpp data-pyjson.cpp data-minari-read.cpp
          data-minari-write.cpp data-d4rl.cpp data-npz.cpp data-io.cpp
  DEPS mimic.core mimic.checkpoint
  PRIVATE_LIBS PkgConfig::MIMIC_DATA_HDF5 nlohmann_json::nlohmann_json)
