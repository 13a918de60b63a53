mimic_test(NAME test_physics_bullet SOURCES test_chain.cpp test_articulation.cpp test_panda.cpp test_tabletop.cpp models.h DEPS mimic.physics.bullet)
