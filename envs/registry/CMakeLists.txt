# mimic.envs.registry: env names -> env and expert factories and each env's hooks. It knows no
# env: every env folder adds its own names from its registration unit (REGISTER in that folder's
# mimic_module call; the :plugin partition says how).
mimic_module(NAME mimic.envs.registry
  INTERFACES registry.cppm registry-types.cppm registry-scene.cppm registry-factory.cppm registry-plugin.cppm
  SOURCES registry.cpp
  DEPS mimic.core mimic.envs.api)
