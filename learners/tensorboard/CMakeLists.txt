# mimic.learners.tensorboard: TensorBoard event files of a run's scalars (Debian's protobuf-lite
# and protoc for the Event messages of event.proto, TFRecord framing with masked CRC32C).
find_program(MIMIC_PROTOC protoc REQUIRED)
pkg_check_modules(MIMIC_PROTOBUF REQUIRED IMPORTED_TARGET protobuf-lite)

set(_gen "${CMAKE_CURRENT_BINARY_DIR}/proto")
add_custom_command(
  OUTPUT "${_gen}/event.pb.cc" "${_gen}/event.pb.h"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${_gen}"
  COMMAND ${MIMIC_PROTOC} --proto_path=${CMAKE_CURRENT_SOURCE_DIR} --cpp_out=${_gen} event.proto
  DEPENDS event.proto
  COMMENT "protoc learners/tensorboard/event.proto")
# Generated code: no -Werror (its style is protoc's), position-independent like every mimic library.
add_library(mimic_tensorboard_proto OBJECT "${_gen}/event.pb.cc")
target_include_directories(mimic_tensorboard_proto SYSTEM PUBLIC "${_gen}")
target_link_libraries(mimic_tensorboard_proto PUBLIC PkgConfig::MIMIC_PROTOBUF)
set_target_properties(mimic_tensorboard_proto PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_SCAN_FOR_MODULES OFF)

mimic_module(NAME mimic.learners.tensorboard
  INTERFACES tensorboard.cppm tensorboard-crc32c.cppm tensorboard-events.cppm
  SOURCES tensorboard-crc32c.cpp tensorboard-events.cpp
  DEPS mimic.core
  PRIVATE_LIBS PkgConfig::MIMIC_PROTOBUF)
target_sources(mimic_learners_tensorboard PRIVATE $<TARGET_OBJECTS:mimic_tensorboard_proto>)
target_include_directories(mimic_learners_tensorboard SYSTEM PRIVATE "${_gen}")
add_dependencies(mimic_learners_tensorboard mimic_tensorboard_proto)
