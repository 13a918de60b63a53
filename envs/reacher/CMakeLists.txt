mimic_module(NAME mimic.envs.reacher
  INTERFACES reacher.cppm reacher-env.cppm reacher-expert.cppm reacher-npz.cppm reacher-course_mlp.cppm
             reacher-noise.cppm
  SOURCES reacher-model.cpp reacher-env.cpp reacher-expert.cpp reacher-npz.cpp reacher-course_mlp.cpp reacher-noise.cpp
  DEPS mimic.core mimic.envs.api mimic.physics.bullet
  REGISTER reacher-register.cpp)
