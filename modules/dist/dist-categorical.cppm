module;
#include <span>
export module mimic.dist:categorical;

import mimic.core;

export namespace mimic::dist {

/// log_softmax of each row: log_probs (batch x k) = logits − logsumexp(row) (max-shifted).
void categorical_log_softmax(std::span<float> log_probs, std::span<const float> logits, int batch, int k);
/// log p(c_b) = logits[b, c_b] − logsumexp(logits[b, :]) for each row; labels in [0, k).
void categorical_log_prob(std::span<float> log_prob, std::span<const float> logits, std::span<const int> labels,
                          int batch, int k);
/// entropy (batch) = −Σ_c p_c log p_c per row.
void categorical_entropy(std::span<float> entropy, std::span<const float> logits, int batch, int k);
/// One exact draw per row from softmax(logits) by inverse CDF (core::Rng::categorical_logits).
void categorical_sample(std::span<int> labels, std::span<const float> logits, int batch, int k, core::Rng& rng);
/// The most likely class per row (first on ties).
void categorical_mode(std::span<int> labels, std::span<const float> logits, int batch, int k);
/// Fused cross-entropy train path: returns −mean_b log p(c_b) and writes d_logits (batch x k,
/// overwrites) = (softmax − onehot)/batch.
float categorical_nll_forward_backward(std::span<float> d_logits, std::span<const float> logits,
                                       std::span<const int> labels, int batch, int k);

}  // namespace mimic::dist
