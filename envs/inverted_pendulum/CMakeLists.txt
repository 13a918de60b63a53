mimic_module(NAME mimic.envs.inverted_pendulum
  INTERFACES inverted_pendulum.cppm inverted_pendulum-env.cppm inverted_pendulum-expert.cppm
  SOURCES inverted_pendulum-model.cpp inverted_pendulum-env.cpp inverted_pendulum-expert.cpp
  DEPS mimic.core mimic.envs.api mimic.physics.bullet
  REGISTER inverted_pendulum-register.cpp)
