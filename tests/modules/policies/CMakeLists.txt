mimic_test(NAME test_policies SOURCES test_policies.cpp test_autoregressive.cpp DEPS mimic.policies)
mimic_test(NAME test_diffusion_policies SOURCES test_diffusion_schedule.cpp test_unet.cpp test_diffusion_policy.cpp test_diffusion_actor.cpp DEPS mimic.policies mimic.tensor)
