module;
#include <cmath>
#include <cstring>
#if defined(__AVX2__)
#include <immintrin.h>
#endif
module mimic.nn;

import mimic.core;
import mimic.tensor;

namespace mimic::nn {

using tensor::Trans;

namespace {
constexpr int kTransposeMinBatch = 16;

#if defined(__AVX2__)
// dst (8 x 8, row stride ld_dst) = transpose of src (8 x 8, row stride ld_src): the classic
// unpack / shuffle / permute2f128 sequence.
inline void transpose8x8(float* dst, long ld_dst, const float* src, long ld_src) {
  __m256 r[8], t[8], u[8];
  for (int k = 0; k < 8; ++k) r[k] = _mm256_loadu_ps(src + k * ld_src);
  for (int k = 0; k < 8; k += 2) {
    t[k] = _mm256_unpacklo_ps(r[k], r[k + 1]);
    t[k + 1] = _mm256_unpackhi_ps(r[k], r[k + 1]);
  }
  for (int k = 0; k < 8; k += 4) {
    u[k] = _mm256_shuffle_ps(t[k], t[k + 2], _MM_SHUFFLE(1, 0, 1, 0));
    u[k + 1] = _mm256_shuffle_ps(t[k], t[k + 2], _MM_SHUFFLE(3, 2, 3, 2));
    u[k + 2] = _mm256_shuffle_ps(t[k + 1], t[k + 3], _MM_SHUFFLE(1, 0, 1, 0));
    u[k + 3] = _mm256_shuffle_ps(t[k + 1], t[k + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  for (int k = 0; k < 4; ++k) {
    _mm256_storeu_ps(dst + k * ld_dst, _mm256_permute2f128_ps(u[k], u[k + 4], 0x20));
    _mm256_storeu_ps(dst + (k + 4) * ld_dst, _mm256_permute2f128_ps(u[k], u[k + 4], 0x31));
  }
}
#endif
}  // namespace

const char* activation_name(Activation a) {
  switch (a) {
    case Activation::none:
      return "none";
    case Activation::relu:
      return "relu";
    case Activation::tanh:
      return "tanh";
    case Activation::mish:
      return "mish";
  }
  return "?";
}

void linear_forward(float* out, const float* inp, const float* weight, const float* bias, int B, int in, int out_dim,
                    float* weight_t) {
  if (bias != nullptr) {
    for (int b = 0; b < B; ++b) std::memcpy(out + static_cast<long>(b) * out_dim, bias, sizeof(float) * out_dim);
  }
  const float beta = bias ? 1.0f : 0.0f;
  // X·Wᵀ with W (out x in) row-major is the one awkward layout; transposing W once with 8 x 8 SIMD
  // blocks and running the unit-stride GEMM beats packing inside the GEMM from batch ~16 up.
  if (weight_t != nullptr && B >= kTransposeMinBatch && out_dim >= 16) {
    // A padded row stride: with a power-of-two stride the 8 rows each block writes share 4 L1 sets.
    const int ld = transpose_ld(out_dim);
    transpose(weight_t, ld, weight, out_dim, in);
    tensor::gemm(Trans::no, Trans::no, B, out_dim, in, 1.0f, inp, in, weight_t, ld, beta, out, out_dim);
    return;
  }
  tensor::gemm(Trans::no, Trans::yes, B, out_dim, in, 1.0f, inp, in, weight, in, beta, out, out_dim);
}

int transpose_ld(int rows) { return rows % 16 == 0 ? rows + 16 : rows; }

void transpose(float* dst, int ld_dst, const float* src, int rows, int cols) {
  const long ld = ld_dst;
  int i = 0;
#if defined(__AVX2__)
  for (; i + 8 <= rows; i += 8) {
    int j = 0;
    for (; j + 8 <= cols; j += 8) transpose8x8(dst + j * ld + i, ld, src + static_cast<long>(i) * cols + j, cols);
    for (; j < cols; ++j)
      for (int r = i; r < i + 8; ++r) dst[j * ld + r] = src[static_cast<long>(r) * cols + j];
  }
#endif
  for (; i < rows; ++i)
    for (int j = 0; j < cols; ++j) dst[j * ld + i] = src[static_cast<long>(i) * cols + j];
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
