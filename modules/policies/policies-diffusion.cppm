/// mimic.policies:diffusion — the diffusion policy's pieces: noise schedules and the DDPM/DDIM
/// samplers, the ConditionalUnet1D noise-prediction network, and the chunking, batched policy.
export module mimic.policies:diffusion;
export import :diffusion_schedule;
export import :unet;
export import :diffusion_policy;
