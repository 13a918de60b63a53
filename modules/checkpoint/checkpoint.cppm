/// mimic.checkpoint: versioned, checksummed checkpoint files of named tensors (parameters,
/// optimiser state, RNG states, normalisation statistics, architecture JSON, metadata), atomic
/// file writes, and .npz / .safetensors export. Depends on mimic.core only.
export module mimic.checkpoint;
export import :tensor;
export import :file;
export import :format;
export import :npz;
