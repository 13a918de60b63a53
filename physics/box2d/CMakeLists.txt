mimic_module(NAME mimic.physics.box2d
  INTERFACES box2d.cppm box2d-world.cppm
  SOURCES box2d-world.cpp
  DEPS mimic.core
  PRIVATE_LIBS PkgConfig::MIMIC_BOX2D)
# Box2D's headers are included only by the implementation unit; no b2* type crosses the
# interface, so importers never need Box2D's include path.
