module;
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
module mimic.policies;

// The inference GEMM micro-kernel: a tile of up to 8 rows × 32 columns held in 16 vector
// accumulators; per k it loads one 32-wide row of the packed panel and broadcasts one value of
// each A row, so every weight is read once per 8 rows and the weight stream is sequential
// (batch-1 inference is bound by reading the weights).
namespace mimic::policies::unet_ops {

namespace {

typedef float V16 __attribute__((vector_size(64)));
typedef std::uint16_t U16x16 __attribute__((ext_vector_type(16)));
typedef std::uint32_t U32x16 __attribute__((ext_vector_type(16)));

inline V16 load16(const float* p) {
  V16 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}

// 32 packed weights of row p as two float vectors: float32 panels load directly; bf16 panels are
// widened (a bf16 is the upper half of a float32, so widening is a 16-bit shift).
inline void load_row(const float* bp, int p, V16& w0, V16& w1) {
  w0 = load16(bp + static_cast<std::ptrdiff_t>(p) * kPanel);
  w1 = load16(bp + static_cast<std::ptrdiff_t>(p) * kPanel + 16);
}
inline void load_row(const std::uint16_t* bp, int p, V16& w0, V16& w1) {
  const std::uint16_t* q = bp + static_cast<std::ptrdiff_t>(p) * kPanel;
  // Generic vector code instead of AVX-512 intrinsics, so the widening also compiles for AVX2.
  U16x16 h0, h1;
  std::memcpy(&h0, q, sizeof h0);
  std::memcpy(&h1, q + 16, sizeof h1);
  const U32x16 lo = __builtin_convertvector(h0, U32x16) << 16;
  const U32x16 hi = __builtin_convertvector(h1, U32x16) << 16;
  std::memcpy(&w0, &lo, sizeof w0);
  std::memcpy(&w1, &hi, sizeof w1);
}

template <int MR, class W>
void tile(int k, const float* const* a, const W* bp, const float* bias, float* const* c, int ncols, bool accumulate) {
  V16 c0[MR], c1[MR];
  const float* ap[MR];
#pragma unroll
  for (int r = 0; r < MR; ++r) {
    c0[r] = V16{};
    c1[r] = V16{};
    ap[r] = a[r];
  }
  for (int p = 0; p < k; ++p) {
    V16 w0, w1;
    load_row(bp, p, w0, w1);
#pragma unroll
    for (int r = 0; r < MR; ++r) {
      const float av = ap[r][p];
      c0[r] += av * w0;
      c1[r] += av * w1;
    }
  }
  alignas(64) float buf[kPanel];
  for (int r = 0; r < MR; ++r) {
    float* dst = c[r];
    if (ncols == kPanel) {
      V16 b0 = bias ? load16(bias) : V16{}, b1 = bias ? load16(bias + 16) : V16{};
      V16 o0 = c0[r] + b0, o1 = c1[r] + b1;
      if (accumulate) {
        o0 += load16(dst);
        o1 += load16(dst + 16);
      }
      std::memcpy(dst, &o0, sizeof(o0));
      std::memcpy(dst + 16, &o1, sizeof(o1));
    } else {
      std::memcpy(buf, &c0[r], sizeof(V16));
      std::memcpy(buf + 16, &c1[r], sizeof(V16));
      for (int j = 0; j < ncols; ++j) {
        const float v = buf[j] + (bias ? bias[j] : 0.0f);
        dst[j] = accumulate ? dst[j] + v : v;
      }
    }
  }
}

}  // namespace

std::size_t packed_size(int k, int n) {
  return static_cast<std::size_t>((n + kPanel - 1) / kPanel) * kPanel * static_cast<std::size_t>(k);
}

void pack_b(float* dst, const float* src, int k, int n, std::ptrdiff_t rs, std::ptrdiff_t cs) {
  const int panels = (n + kPanel - 1) / kPanel;
  for (int pn = 0; pn < panels; ++pn)
    for (int p = 0; p < k; ++p)
      for (int j = 0; j < kPanel; ++j) {
        const int col = pn * kPanel + j;
        dst[(static_cast<std::size_t>(pn) * k + p) * kPanel + j] = col < n ? src[p * rs + col * cs] : 0.0f;
      }
}

namespace {

template <class W>
void gemm_rows_impl(int m, int n, int k, const float* const* a, const W* bp, const float* bias, float* const* c,
                    bool accumulate) {
  const int panels = (n + kPanel - 1) / kPanel;
  float* cp[8];
  for (int pn = 0; pn < panels; ++pn) {
    const int c0 = pn * kPanel, nc = std::min(kPanel, n - c0);
    const W* panel = bp + static_cast<std::size_t>(pn) * k * kPanel;
    const float* pb = bias ? bias + c0 : nullptr;
    // A bias shorter than a full panel cannot be read 32-wide.
    float bias_pad[kPanel];
    if (pb && nc < kPanel) {
      std::fill(bias_pad, bias_pad + kPanel, 0.0f);
      std::copy(pb, pb + nc, bias_pad);
      pb = bias_pad;
    }
    for (int m0 = 0; m0 < m; m0 += 8) {
      const int mr = std::min(8, m - m0);
      for (int r = 0; r < mr; ++r) cp[r] = c[m0 + r] + c0;
      const float* const* ar = a + m0;
      switch (mr) {
        case 8:
          tile<8>(k, ar, panel, pb, cp, nc, accumulate);
          break;
        case 7:
          tile<7>(k, ar, panel, pb, cp, nc, accumulate);
          break;
        case 6:
          tile<6>(k, ar, panel, pb, cp, nc, accumulate);
          break;
        case 5:
          tile<5>(k, ar, panel, pb, cp, nc, accumulate);
          break;
        case 4:
          tile<4>(k, ar, panel, pb, cp, nc, accumulate);
          break;
        case 3:
          tile<3>(k, ar, panel, pb, cp, nc, accumulate);
          break;
        case 2:
          tile<2>(k, ar, panel, pb, cp, nc, accumulate);
          break;
        default:
          tile<1>(k, ar, panel, pb, cp, nc, accumulate);
          break;
      }
    }
  }
}

}  // namespace

void gemm_rows(int m, int n, int k, const float* const* a, const float* bp, const float* bias, float* const* c,
               bool accumulate) {
  gemm_rows_impl(m, n, k, a, bp, bias, c, accumulate);
}

void gemm_rows(int m, int n, int k, const float* const* a, const std::uint16_t* bp, const float* bias, float* const* c,
               bool accumulate) {
  gemm_rows_impl(m, n, k, a, bp, bias, c, accumulate);
}

void to_bf16(std::uint16_t* dst, const float* src, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    // Round to nearest even on the dropped 16 bits (finite weights only).
    std::uint32_t u;
    std::memcpy(&u, src + i, 4);
    u += 0x7FFFu + ((u >> 16) & 1u);
    dst[i] = static_cast<std::uint16_t>(u >> 16);
  }
}

}  // namespace mimic::policies::unet_ops
