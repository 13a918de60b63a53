# The diffusion policy's files of mimic.policies (owned by the diffusion engineer), added to the
# target that modules/policies/CMakeLists.txt declares.
target_sources(mimic_policies
  PUBLIC FILE_SET CXX_MODULES BASE_DIRS ${CMAKE_CURRENT_SOURCE_DIR} FILES
    policies-diffusion.cppm policies-diffusion_schedule.cppm policies-unet.cppm policies-diffusion_policy.cppm
    policies-adaptor.cppm
  PRIVATE
    policies-diffusion_schedule.cpp policies-unet.cpp policies-unet_ops.cpp policies-unet_conv.cpp policies-unet_graph.cpp policies-diffusion_policy.cpp
    policies-unet_kernel.cpp policies-unet_infer.cpp policies-adaptor.cpp policies-diffusion_io.cpp)
target_link_libraries(mimic_policies PUBLIC mimic_tensor)
