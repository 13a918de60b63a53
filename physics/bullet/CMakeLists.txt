mimic_module(NAME mimic.physics.bullet
  INTERFACES bullet.cppm bullet-chain.cppm bullet-articulation.cppm
             bullet-pose.cppm bullet-panda_urdf.cppm bullet-panda.cppm bullet-panda_ik.cppm
             bullet-tabletop.cppm bullet-tabletop_scene.cppm
  SOURCES bullet-chain.cpp bullet-articulation.cpp
          bullet-pose.cpp bullet-panda.cpp bullet-panda_ik.cpp
          bullet-tabletop.cpp bullet-tabletop_robot.cpp bullet-tabletop_drive.cpp bullet-tabletop_contacts.cpp
  DEPS mimic.core
  PRIVATE_LIBS PkgConfig::MIMIC_BULLET Eigen3::Eigen)
# Bullet's headers need BT_USE_DOUBLE_PRECISION in every unit that includes them; the pkg-config
# target carries it, but only privately, so the implementation units get it and importers do not
# (no bt* type crosses the interface). Eigen (the IK's small dense solves) is private likewise.
