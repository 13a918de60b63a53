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
void relu_forward(float* post, const float* pre, int n);

typedef float V16 __attribute__((ext_vector_type(16)));
inline V16 load16(const float* p) {
  V16 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store16(float* p, V16 v) { std::memcpy(p, &v, sizeof v); }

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

namespace {
// out (B x out_dim) = inp · weightᵀ (no bias).
void matmul_wt(float* out, const float* inp, const float* weight, int B, int in, int out_dim, float* weight_t) {
  // X·Wᵀ with W (out x in) row-major is the one awkward layout; transposing W once with 8 x 8 SIMD
  // blocks and running the unit-stride GEMM beats packing inside the GEMM from batch ~16 up.
  if (weight_t != nullptr && B >= kTransposeMinBatch && out_dim >= 16) {
    // A padded row stride: with a power-of-two stride the 8 rows each block writes share 4 L1 sets.
    const int ld = transpose_ld(out_dim);
    transpose(weight_t, ld, weight, out_dim, in);
    tensor::gemm(Trans::no, Trans::no, B, out_dim, in, 1.0f, inp, in, weight_t, ld, 0.0f, out, out_dim);
    return;
  }
  tensor::gemm(Trans::no, Trans::yes, B, out_dim, in, 1.0f, inp, in, weight, in, 0.0f, out, out_dim);
}

// y = y + bias per row, then ReLU when `relu` (x < 0 → 0, so NaN stays NaN): one pass.
void add_bias_relu(float* y, const float* bias, int B, int n, bool relu) {
  for (int b = 0; b < B; ++b) {
    float* row = y + static_cast<long>(b) * n;
    int j = 0;
    for (; j + 16 <= n; j += 16) {
      V16 v = load16(row + j);
      if (bias != nullptr) v = v + load16(bias + j);
      if (relu) v = v < 0.0f ? V16(0.0f) : v;
      store16(row + j, v);
    }
    for (; j < n; ++j) {
      float v = row[j] + (bias != nullptr ? bias[j] : 0.0f);
      row[j] = relu && v < 0.0f ? 0.0f : v;
    }
  }
}
}  // namespace

// From this batch up the GEMM's packed path (tensor::gemm_fused) takes X·Wᵀ straight from the
// (out x in) weight and adds the bias (and ReLU) in its final store; below it the explicit Wᵀ copy
// and the unpacked GEMM stay faster (nn_bench mlp_train_step/32 and /64, measured against both).
constexpr int kFusedMinBatch = 128;

void linear_forward(float* out, const float* inp, const float* weight, const float* bias, int B, int in, int out_dim,
                    float* weight_t) {
  if (B >= kFusedMinBatch) {
    tensor::gemm_fused(Trans::no, Trans::yes, B, out_dim, in, 1.0f, inp, in, weight, in, 0.0f, out, out_dim, bias,
                       false);
    return;
  }
  matmul_wt(out, inp, weight, B, in, out_dim, weight_t);
  if (bias != nullptr) add_bias_relu(out, bias, B, out_dim, false);
}

void linear_relu_forward(float* out, const float* inp, const float* weight, const float* bias, int B, int in,
                         int out_dim, float* weight_t) {
  if (B >= kFusedMinBatch) {
    tensor::gemm_fused(Trans::no, Trans::yes, B, out_dim, in, 1.0f, inp, in, weight, in, 0.0f, out, out_dim, bias,
                       true);
    return;
  }
  matmul_wt(out, inp, weight, B, in, out_dim, weight_t);
  add_bias_relu(out, bias, B, out_dim, true);
}

namespace {
#if defined(__AVX512F__)
// R (8 or 16) dot products y[o..o+R) = W[o..o+R, :]·x over k = in, 16 lanes at a time with a
// masked tail. One x vector feeds R rows, so the loop is bound by streaming W, not by loads of x.
// The accumulators are folded 8 at a time into one 8-lane vector by a horizontal-add tree instead
// of R separate horizontal sums.
inline __m256 fold8(const __m512* acc) {
  __m256 h[8];
  for (int r = 0; r < 8; ++r) h[r] = _mm256_add_ps(_mm512_castps512_ps256(acc[r]), _mm512_extractf32x8_ps(acc[r], 1));
  const __m256 t0 = _mm256_hadd_ps(h[0], h[1]), t1 = _mm256_hadd_ps(h[2], h[3]);
  const __m256 t2 = _mm256_hadd_ps(h[4], h[5]), t3 = _mm256_hadd_ps(h[6], h[7]);
  const __m256 u0 = _mm256_hadd_ps(t0, t1), u1 = _mm256_hadd_ps(t2, t3);
  return _mm256_add_ps(_mm256_permute2f128_ps(u0, u1, 0x20), _mm256_permute2f128_ps(u0, u1, 0x31));
}

template <int R>
inline void dot_rows(__m256 (&out)[R / 8], const float* w, long ldw, const float* x, int in) {
  __m512 acc[R];
  for (int r = 0; r < R; ++r) acc[r] = _mm512_setzero_ps();
  int c = 0;
  for (; c + 16 <= in; c += 16) {
    const __m512 xv = _mm512_loadu_ps(x + c);
#pragma clang loop unroll(full)
    for (int r = 0; r < R; ++r) acc[r] = _mm512_fmadd_ps(_mm512_loadu_ps(w + r * ldw + c), xv, acc[r]);
  }
  if (c < in) {
    const __mmask16 m = static_cast<__mmask16>((1u << (in - c)) - 1u);
    const __m512 xv = _mm512_maskz_loadu_ps(m, x + c);
#pragma clang loop unroll(full)
    for (int r = 0; r < R; ++r) acc[r] = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, w + r * ldw + c), xv, acc[r]);
  }
  for (int g = 0; g < R / 8; ++g) out[g] = fold8(acc + 8 * g);
}

// The same for in = 16·NC exactly (hidden sizes 64, 128, 256): x lives in NC registers, so the
// loop issues only W loads, rows one after another in memory order (prefetch-friendly).
template <int NC>
inline __m256 dot8_xreg(const float* w, long ldw, const __m512 (&xv)[NC]) {
  __m512 acc[8];
  for (int r = 0; r < 8; ++r) acc[r] = _mm512_setzero_ps();
#pragma clang loop unroll(full)
  for (int c = 0; c < NC; ++c)
#pragma clang loop unroll(full)
    for (int r = 0; r < 8; ++r) acc[r] = _mm512_fmadd_ps(_mm512_loadu_ps(w + r * ldw + 16 * c), xv[c], acc[r]);
  return fold8(acc);
}

inline __m256 finish8(__m256 s, const float* bias, bool relu) {
  if (bias != nullptr) s = _mm256_add_ps(s, _mm256_loadu_ps(bias));
  // x < 0 → 0, otherwise x: NaN stays NaN.
  if (relu) s = _mm256_blendv_ps(s, _mm256_setzero_ps(), _mm256_cmp_ps(s, _mm256_setzero_ps(), _CMP_LT_OQ));
  return s;
}

inline float dot1(const float* w, const float* x, int in) {
  __m512 acc = _mm512_setzero_ps();
  int c = 0;
  for (; c + 16 <= in; c += 16) acc = _mm512_fmadd_ps(_mm512_loadu_ps(w + c), _mm512_loadu_ps(x + c), acc);
  if (c < in) {
    const __mmask16 m = static_cast<__mmask16>((1u << (in - c)) - 1u);
    acc = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, w + c), _mm512_maskz_loadu_ps(m, x + c), acc);
  }
  return _mm512_reduce_add_ps(acc);
}
#endif
}  // namespace

void linear_forward_rows(float* out, const float* inp, const float* weight, const float* bias, int B, int in,
                         int out_dim, bool relu) {
#if defined(__AVX512F__)
  for (int b = 0; b < B; ++b) {
    const float* x = inp + static_cast<long>(b) * in;
    float* y = out + static_cast<long>(b) * out_dim;
    int o = 0;
    if (in == 256 || in == 128 || in == 64) {
      // Specialised widths: x in registers (hand-written for the 11→256→256→2 policy's hidden layer).
      auto run = [&]<int NC>() {
        __m512 xv[NC];
        for (int c = 0; c < NC; ++c) xv[c] = _mm512_loadu_ps(x + 16 * c);
        for (; o + 8 <= out_dim; o += 8)
          _mm256_storeu_ps(y + o, finish8(dot8_xreg<NC>(weight + static_cast<long>(o) * in, in, xv),
                                          bias ? bias + o : nullptr, relu));
      };
      if (in == 256)
        run.template operator()<16>();
      else if (in == 128)
        run.template operator()<8>();
      else
        run.template operator()<4>();
    }
    for (; o + 16 <= out_dim; o += 16) {
      __m256 s[2];
      dot_rows<16>(s, weight + static_cast<long>(o) * in, in, x, in);
      _mm256_storeu_ps(y + o, finish8(s[0], bias ? bias + o : nullptr, relu));
      _mm256_storeu_ps(y + o + 8, finish8(s[1], bias ? bias + o + 8 : nullptr, relu));
    }
    for (; o + 8 <= out_dim; o += 8) {
      __m256 s[1];
      dot_rows<8>(s, weight + static_cast<long>(o) * in, in, x, in);
      _mm256_storeu_ps(y + o, finish8(s[0], bias ? bias + o : nullptr, relu));
    }
    for (; o < out_dim; ++o) {
      float v = dot1(weight + static_cast<long>(o) * in, x, in) + (bias != nullptr ? bias[o] : 0.0f);
      y[o] = relu && v < 0.0f ? 0.0f : v;
    }
  }
#else
  linear_forward(out, inp, weight, bias, B, in, out_dim);
  if (relu) relu_forward(out, out, B * out_dim);
#endif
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
