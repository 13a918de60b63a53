mimic_module(NAME mimic.physics.bullet
  INTERFACES bullet.cppm bullet-chain.cppm bullet-articulation.cppm
  SOURCES bullet-chain.cpp bullet-articulation.cpp
  DEPS mimic.core
  PRIVATE_LIBS PkgConfig::MIMIC_BULLET)
# Bullet's headers need BT_USE_DOUBLE_PRECISION in every unit that includes them; the pkg-config
# target carries it, but only privately, so the implementation units get it and importers do not
# (no bt* type crosses the interface).
