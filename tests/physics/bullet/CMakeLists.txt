mimic_test(NAME test_physics_bullet SOURCES test_chain.cpp test_articulation.cpp models.h DEPS mimic.physics.bullet)
