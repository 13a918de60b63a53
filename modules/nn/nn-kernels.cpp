module;
#include <cmath>
#include <cstring>
module mimic.nn;

import mimic.core;
import mimic.tensor;

namespace mimic::nn {

using tensor::Trans;

const char* activation_name(Activation a) {
  switch (a) {
    case Activation::none: return "none";
    case Activation::relu: return "relu";
    case Activation::tanh: return "tanh";
    case Activation::mish: return "mish";
  }
  return "?";
}

void linear_forward(float* out, const float* inp, const float* weight, const float* bias, int B, int in, int out_dim) {
  if (bias != nullptr) {
    for (int b = 0; b < B; ++b) std::memcpy(out + static_cast<long>(b) * out_dim, bias, sizeof(float) * out_dim);
  }
  tensor::gemm(Trans::no, Trans::yes, B, out_dim, in, 1.0f, inp, in, weight, in, bias ? 1.0f : 0.0f, out, out_dim);
}

void linear_backward(float* dinp, float* dweight, float* dbias, const float* dout, const float* inp,
                     const float* weight, int B, int in, int out_dim, bool accumulate_dinp) {
  tensor::gemm(Trans::yes, Trans::no, out_dim, in, B, 1.0f, dout, out_dim, inp, in, 1.0f, dweight, in);
  if (dbias != nullptr) {
    for (int b = 0; b < B; ++b) {
      const float* row = dout + static_cast<long>(b) * out_dim;
      for (int o = 0; o < out_dim; ++o) dbias[o] += row[o];
    }
  }
  if (dinp != nullptr)
    tensor::gemm(Trans::no, Trans::no, B, in, out_dim, 1.0f, dout, out_dim, weight, in, accumulate_dinp ? 1.0f : 0.0f,
                 dinp, in);
}

namespace {
typedef float V16 __attribute__((ext_vector_type(16)));
typedef int I16 __attribute__((ext_vector_type(16)));
inline V16 load16(const float* p) {
  V16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store16(float* p, V16 v) { std::memcpy(p, &v, sizeof v); }

// Branch-free selects in 16-lane vectors: a data-dependent branch per element mispredicts about
// half the time on ReLU masks, which cost more than the GEMMs around it.
// Forward keeps x unless x < 0, so NaN passes through instead of becoming 0.
void relu_forward(float* post, const float* pre, int n) {
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    const V16 x = load16(pre + i);
    store16(post + i, x < 0.0f ? V16(0.0f) : x);
  }
  for (; i < n; ++i) post[i] = pre[i] < 0.0f ? 0.0f : pre[i];
}
void relu_backward(float* dpre, const float* dpost, const float* post, int n) {
  int i = 0;
  for (; i + 16 <= n; i += 16) {
    const V16 y = load16(post + i), d = load16(dpost + i);
    store16(dpre + i, y > 0.0f ? d : V16(0.0f));
  }
  for (; i < n; ++i) dpre[i] = post[i] > 0.0f ? dpost[i] : 0.0f;
}

// softplus with PyTorch's threshold 20 (above it softplus(x) = x to float precision).
inline float softplus(float x) { return x > 20.0f ? x : std::log1p(std::exp(x)); }
}  // namespace

void activation_forward(Activation act, float* post, const float* pre, int n) {
  switch (act) {
    case Activation::none:
      if (post != pre) std::memcpy(post, pre, sizeof(float) * n);
      return;
    case Activation::relu:
      relu_forward(post, pre, n);
      return;
    case Activation::tanh:
      for (int i = 0; i < n; ++i) post[i] = std::tanh(pre[i]);
      return;
    case Activation::mish:
      for (int i = 0; i < n; ++i) post[i] = pre[i] * std::tanh(softplus(pre[i]));
      return;
  }
}

void activation_backward(Activation act, float* dpre, const float* dpost, const float* pre, const float* post, int n) {
  switch (act) {
    case Activation::none:
      if (dpre != dpost) std::memcpy(dpre, dpost, sizeof(float) * n);
      return;
    case Activation::relu:
      relu_backward(dpre, dpost, post, n);
      return;
    case Activation::tanh:
      for (int i = 0; i < n; ++i) dpre[i] = dpost[i] * (1.0f - post[i] * post[i]);
      return;
    case Activation::mish:
      for (int i = 0; i < n; ++i) {
        // d/dx x·tanh(sp(x)) = tanh(sp) + x·(1 − tanh²(sp))·sigmoid(x)
        const float x = pre[i];
        const float t = std::tanh(softplus(x));
        const float s = 1.0f / (1.0f + std::exp(-x));
        dpre[i] = dpost[i] * (t + x * (1.0f - t * t) * s);
      }
      return;
  }
}

float mse_forward_backward(float* dpred, const float* pred, const float* target, int n) {
  core::check(n > 0, "mse_forward_backward: empty input");
  double sum = 0.0;
  const float scale = 2.0f / static_cast<float>(n);
  for (int i = 0; i < n; ++i) {
    const float d = pred[i] - target[i];
    sum += static_cast<double>(d) * d;
    if (dpred != nullptr) dpred[i] = scale * d;
  }
  return static_cast<float>(sum / n);
}

bool all_finite(const float* x, int n) {
  // Multiplying by zero turns every finite value into 0 and NaN/Inf into NaN; one sum catches all.
  float acc = 0.0f;
  for (int i = 0; i < n; ++i) acc += x[i] * 0.0f;
  return acc == 0.0f;
}

}  // namespace mimic::nn
