module;
#include <algorithm>
#include <cmath>
#include <span>
#include <string>
module mimic.dist;

import mimic.core;

namespace mimic::dist {

namespace {
void check_logits(std::size_t size, int batch, int k, const char* op) {
  if (!(batch > 0 && k > 0)) [[unlikely]]
    core::fail(std::string(op) + ": batch and k must be positive");
  if (!(size == static_cast<std::size_t>(batch) * k)) [[unlikely]]
    core::fail(std::string(op) + ": logits have " + std::to_string(size) + " floats, expected (" +
               std::to_string(batch) + " x " + std::to_string(k) + ")");
}
void check_rows(std::size_t size, int batch, const char* what, const char* op) {
  if (!(size == static_cast<std::size_t>(batch))) [[unlikely]]
    core::fail(std::string(op) + ": " + what + " has " + std::to_string(size) + " entries, expected (" +
               std::to_string(batch) + ")");
}
// Max-shifted logsumexp of one row, in double.
double logsumexp(const float* row, int k) {
  float mx = row[0];
  for (int c = 1; c < k; ++c) mx = std::max(mx, row[c]);
  if (!std::isfinite(mx)) return mx;  // all −Inf, +Inf or NaN: let it propagate
  double s = 0.0;
  for (int c = 0; c < k; ++c) s += std::exp(static_cast<double>(row[c]) - mx);
  return mx + std::log(s);
}
void check_label(int label, int k, const char* op) {
  if (!(label >= 0 && label < k)) [[unlikely]]
    core::fail(std::string(op) + ": label " + std::to_string(label) + " outside [0, " + std::to_string(k) + ")");
}
}  // namespace

void categorical_log_softmax(std::span<float> log_probs, std::span<const float> logits, int batch, int k) {
  check_logits(logits.size(), batch, k, "categorical_log_softmax");
  check_logits(log_probs.size(), batch, k, "categorical_log_softmax");
  for (int b = 0; b < batch; ++b) {
    const float* row = logits.data() + static_cast<std::size_t>(b) * k;
    const double lse = logsumexp(row, k);
    for (int c = 0; c < k; ++c) log_probs[static_cast<std::size_t>(b) * k + c] = static_cast<float>(row[c] - lse);
  }
}

void categorical_log_prob(std::span<float> log_prob, std::span<const float> logits, std::span<const int> labels,
                          int batch, int k) {
  const char* op = "categorical_log_prob";
  check_logits(logits.size(), batch, k, op);
  check_rows(labels.size(), batch, "labels", op);
  check_rows(log_prob.size(), batch, "log_prob", op);
  for (int b = 0; b < batch; ++b) {
    check_label(labels[b], k, op);
    const float* row = logits.data() + static_cast<std::size_t>(b) * k;
    log_prob[b] = static_cast<float>(row[labels[b]] - logsumexp(row, k));
  }
}

void categorical_entropy(std::span<float> entropy, std::span<const float> logits, int batch, int k) {
  const char* op = "categorical_entropy";
  check_logits(logits.size(), batch, k, op);
  check_rows(entropy.size(), batch, "entropy", op);
  for (int b = 0; b < batch; ++b) {
    const float* row = logits.data() + static_cast<std::size_t>(b) * k;
    const double lse = logsumexp(row, k);
    double h = 0.0;
    for (int c = 0; c < k; ++c) {
      const double lp = row[c] - lse;
      const double p = std::exp(lp);
      if (p > 0) h -= p * lp;  // 0·log 0 = 0, as torch's probs·logits with clamped logits gives
    }
    entropy[b] = static_cast<float>(h);
  }
}

void categorical_sample(std::span<int> labels, std::span<const float> logits, int batch, int k, core::Rng& rng) {
  const char* op = "categorical_sample";
  check_logits(logits.size(), batch, k, op);
  check_rows(labels.size(), batch, "labels", op);
  for (int b = 0; b < batch; ++b)
    labels[b] = static_cast<int>(rng.categorical_logits(logits.subspan(static_cast<std::size_t>(b) * k, k)));
}

void categorical_mode(std::span<int> labels, std::span<const float> logits, int batch, int k) {
  const char* op = "categorical_mode";
  check_logits(logits.size(), batch, k, op);
  check_rows(labels.size(), batch, "labels", op);
  for (int b = 0; b < batch; ++b) {
    const float* row = logits.data() + static_cast<std::size_t>(b) * k;
    labels[b] = static_cast<int>(std::max_element(row, row + k) - row);
  }
}

float categorical_nll_forward_backward(std::span<float> d_logits, std::span<const float> logits,
                                       std::span<const int> labels, int batch, int k) {
  const char* op = "categorical_nll_forward_backward";
  check_logits(logits.size(), batch, k, op);
  check_logits(d_logits.size(), batch, k, op);
  check_rows(labels.size(), batch, "labels", op);
  const double inv_b = 1.0 / batch;
  double loss = 0.0;
  for (int b = 0; b < batch; ++b) {
    check_label(labels[b], k, op);
    const float* row = logits.data() + static_cast<std::size_t>(b) * k;
    float* drow = d_logits.data() + static_cast<std::size_t>(b) * k;
    const double lse = logsumexp(row, k);
    loss -= row[labels[b]] - lse;
    for (int c = 0; c < k; ++c)
      drow[c] = static_cast<float>((std::exp(row[c] - lse) - (c == labels[b] ? 1.0 : 0.0)) * inv_b);
  }
  return static_cast<float>(loss * inv_b);
}

}  // namespace mimic::dist
