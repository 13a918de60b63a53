mimic_test(NAME test_physics_box2d SOURCES test_world.cpp DEPS mimic.core mimic.physics.box2d)
