# zlib (CRC32), libzip (.npz) and nlohmann-json (architecture JSON, .safetensors headers) are
# used only inside this module's implementation; no third-party type is exported.
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
pkg_check_modules(MIMIC_CKPT_LIBZIP REQUIRED IMPORTED_TARGET GLOBAL libzip)

mimic_module(NAME mimic.checkpoint
  INTERFACES checkpoint.cppm checkpoint-tensor.cppm checkpoint-file.cppm checkpoint-format.cppm
             checkpoint-npz.cppm checkpoint-bytes.cppm
  SOURCES checkpoint-tensor.cpp checkpoint-file.cpp checkpoint-format.cpp checkpoint-arch.cpp
          checkpoint-rw.cpp checkpoint-npy.cpp checkpoint-npz.cpp checkpoint-safetensors.cpp
  DEPS mimic.core
  PRIVATE_LIBS ZLIB::ZLIB PkgConfig::MIMIC_CKPT_LIBZIP nlohmann_json::nlohmann_json)
