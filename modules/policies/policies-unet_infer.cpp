module;
#include <xmmintrin.h>
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <vector>
module mimic.policies;
import mimic.core;

// UnetInfer: every activation lives in a channels-last buffer with a halo of kHalo zero rows
// before and after each sample, (B, L + 2·kHalo, C). A convolution's im2col row for output t is
// then the contiguous slice starting at input row t·stride − pad, so the GEMM reads the buffer in
// place; convolutions write straight into the next layer's padded input.
namespace mimic::policies {

namespace ops = unet_ops;

namespace {
constexpr int kHalo = 2;  // ≥ kernel/2 for k = 5, ≥ 1 for the strided and transposed convs
}

struct UnetInfer::Impl {
  struct Packed {
    std::size_t off = 0;
    int k = 0, n = 0;
  };
  struct Res {
    Packed c1, c2, film, res;
    std::size_t f = 0, out = 0;  // padded buffers (B, L + 2h, cout)
    int len = 0, cin = 0, cout = 0;
  };
  UnetLayout lay;
  const float* w = nullptr;  // the raw slab (biases, GroupNorm affine)
  std::vector<float> pack;
  std::vector<std::uint16_t> pack16;  // bf16 copy of pack (when prepared with bf16)
  bool bf16 = false;
  Packed emb1, emb2, fconv, fout;
  std::vector<Res> down, mid, up;
  std::vector<Packed> ds;
  std::vector<Packed> us_even, us_odd;
  int cap = 0, horizon = 0;
  std::vector<float> arena;
  std::size_t x_in = 0, emb0 = 0, e1 = 0, e2 = 0, cond = 0, condm = 0, film = 0, fa = 0;
  std::vector<std::size_t> ds_out, us_out, cat;
  std::vector<const float*> arows;
  std::vector<float*> crows;
  std::vector<float> freqs;
  float gn_mean[1024], gn_rstd[1024];

  float* p(std::size_t off) { return arena.data() + off; }

  // Packs a GEMM operand (k x n) whose element (p, j) is src[p·rs + j·cs].
  Packed add(std::vector<float>& dst, const float* src, int k, int n, std::ptrdiff_t rs, std::ptrdiff_t cs) {
    Packed q{dst.size(), k, n};
    dst.resize(dst.size() + ops::packed_size(k, n));
    ops::pack_b(dst.data() + q.off, src, k, n, rs, cs);
    return q;
  }
  // Conv1d weight (cout, cin, kk) as B (kk·cin x cout) with row j·cin + ci (taps outer: the
  // padded buffer's rows t … t + kk − 1 are contiguous).
  Packed add_conv(std::vector<float>& dst, const LayerParams& lp) {
    Packed q{dst.size(), lp.k * lp.in, lp.out};
    dst.resize(dst.size() + ops::packed_size(q.k, q.n));
    std::vector<float> tmp(static_cast<std::size_t>(q.k) * q.n);
    const float* src = w + lp.w;
    for (int co = 0; co < lp.out; ++co)
      for (int ci = 0; ci < lp.in; ++ci)
        for (int j = 0; j < lp.k; ++j)
          tmp[(static_cast<std::size_t>(j) * lp.in + ci) * lp.out + co] =
              src[(static_cast<std::size_t>(co) * lp.in + ci) * lp.k + j];
    ops::pack_b(dst.data() + q.off, tmp.data(), q.k, q.n, q.n, 1);
    return q;
  }
  Res add_res(std::vector<float>& dst, const ResBlockParams& rp) {
    Res r;
    r.c1 = add_conv(dst, rp.conv1);
    r.c2 = add_conv(dst, rp.conv2);
    r.film = add(dst, w + rp.film.w, rp.film.in, rp.film.out, 1, rp.film.in);
    if (rp.res.out > 0) r.res = add_conv(dst, rp.res);
    r.cin = rp.conv1.in;
    r.cout = rp.conv1.out;
    return r;
  }

  void pack_all(const float* params) {
    w = params;
    std::vector<float> dst;
    emb1 = add(dst, w + lay.emb1.w, lay.emb1.in, lay.emb1.out, 1, lay.emb1.in);
    emb2 = add(dst, w + lay.emb2.w, lay.emb2.in, lay.emb2.out, 1, lay.emb2.in);
    auto keep = [](std::vector<Res>& dstv, std::vector<Res> fresh) {
      if (dstv.size() != fresh.size()) {
        dstv = std::move(fresh);
        return;
      }
      for (std::size_t i = 0; i < fresh.size(); ++i) {  // keep buffer offsets and lengths
        fresh[i].f = dstv[i].f;
        fresh[i].out = dstv[i].out;
        fresh[i].len = dstv[i].len;
        dstv[i] = fresh[i];
      }
    };
    std::vector<Res> d, m, u;
    for (const auto& rp : lay.down) d.push_back(add_res(dst, rp));
    for (const auto& rp : lay.mid) m.push_back(add_res(dst, rp));
    for (const auto& rp : lay.up) u.push_back(add_res(dst, rp));
    keep(down, std::move(d));
    keep(mid, std::move(m));
    keep(up, std::move(u));
    ds.clear();
    for (const auto& lp : lay.downsample) ds.push_back(add_conv(dst, lp));
    us_even.clear();
    us_odd.clear();
    for (const auto& lp : lay.upsample) {
      // ConvTranspose1d(k 4, s 2, p 1): out[2u] = x[u−1]·W[:,:,3] + x[u]·W[:,:,1] and
      // out[2u+1] = x[u]·W[:,:,2] + x[u+1]·W[:,:,0]; W is (cin, cout, 4).
      const int ci = lp.in, co = lp.out;
      std::vector<float> e(static_cast<std::size_t>(2) * ci * co), o(e.size());
      const float* src = w + lp.w;
      for (int c = 0; c < ci; ++c)
        for (int j = 0; j < co; ++j) {
          const float* wt = src + (static_cast<std::size_t>(c) * co + j) * 4;
          e[static_cast<std::size_t>(c) * co + j] = wt[3];
          e[static_cast<std::size_t>(ci + c) * co + j] = wt[1];
          o[static_cast<std::size_t>(c) * co + j] = wt[2];
          o[static_cast<std::size_t>(ci + c) * co + j] = wt[0];
        }
      us_even.push_back(add(dst, e.data(), 2 * ci, co, co, 1));
      us_odd.push_back(add(dst, o.data(), 2 * ci, co, co, 1));
    }
    fconv = add_conv(dst, lay.final_conv);
    fout = add_conv(dst, lay.final_out);
    pack = std::move(dst);
  }

  void plan(int b, int h) {
    const auto& c = lay.config;
    const int levels = static_cast<int>(c.down_dims.size());
    std::size_t used = 0;
    auto take = [&](std::size_t n) {
      const std::size_t o = used;
      used += (n + 15) / 16 * 16;
      return o;
    };
    const std::size_t B = static_cast<std::size_t>(b);
    auto padded = [&](int len, int ch) { return take(B * (len + 2 * kHalo) * ch); };
    x_in = padded(h, c.input_dim);
    const int e = c.embed_dim;
    emb0 = take(B * e);
    e1 = take(B * 4 * e);
    e2 = take(B * e);
    cond = take(B * lay.cond_dim);
    condm = take(B * lay.cond_dim);
    int max_c = 0;
    auto block = [&](Res& r, int len) {
      r.len = len;
      r.f = padded(len, r.cout);
      r.out = padded(len, r.cout);
      max_c = std::max(max_c, r.cout);
    };
    int len = h;
    ds_out.clear();
    us_out.clear();
    cat.clear();
    for (int l = 0; l < levels; ++l) {
      block(down[2 * l], len);
      block(down[2 * l + 1], len);
      if (l + 1 < levels) {
        len /= 2;
        ds_out.push_back(padded(len, c.down_dims[l]));
      }
    }
    block(mid[0], len);
    block(mid[1], len);
    for (int u = 0; u + 1 < levels; ++u) {
      cat.push_back(padded(len, lay.up[2 * u].conv1.in));
      block(up[2 * u], len);
      block(up[2 * u + 1], len);
      len *= 2;
      us_out.push_back(padded(len, lay.upsample[u].out));
    }
    fa = take(B * h * c.down_dims[0]);
    film = take(B * 2 * static_cast<std::size_t>(max_c));
    arena.assign(used, 0.0f);  // halos are zero and stay zero: only interiors are written
    arows.resize(B * h);
    crows.resize(B * h);
    cap = b;
    horizon = h;
    core::check(b * c.groups <= 1024, "UnetInfer: batch x groups > 1024");
  }

  // One GEMM over `count` rows per sample: A row (b, t) = in + (b·in_rows + in_start + t·in_step)·lda,
  // C row (b, t) = out + (b·out_rows + out_start + t·out_step)·ldc.
  void gemm(int nb, int count, const Packed& q, const float* bias, const float* in, int in_rows, int in_start,
            int in_step, int lda, float* out, int out_rows, int out_start, int out_step, int ldc, bool acc) {
    std::size_t r = 0;
    for (int b = 0; b < nb; ++b)
      for (int t = 0; t < count; ++t, ++r) {
        arows[r] = in + (static_cast<std::size_t>(b) * in_rows + in_start + t * in_step) * lda;
        crows[r] = out + (static_cast<std::size_t>(b) * out_rows + out_start + t * out_step) * ldc;
      }
    if (bf16)
      ops::gemm_rows(static_cast<int>(r), q.n, q.k, arows.data(), pack16.data() + q.off, bias, crows.data(), acc);
    else
      ops::gemm_rows(static_cast<int>(r), q.n, q.k, arows.data(), pack.data() + q.off, bias, crows.data(), acc);
  }

  // GroupNorm (+ Mish) in place on each sample's interior rows of a padded buffer.
  void gn_mish(float* buf, int nb, int len, int ch, const LayerParams& gn) {
    for (int b = 0; b < nb; ++b) {
      float* s = buf + (static_cast<std::size_t>(b) * (len + 2 * kHalo) + kHalo) * ch;
      ops::gn_fwd(s, gn_mean, gn_rstd, s, w + gn.w, w + gn.b, 1, len, ch, lay.config.groups);
      ops::mish_fwd(s, s, static_cast<std::size_t>(len) * ch);
    }
  }

  void res_forward(const ResBlockParams& rp, Res& r, const float* x, int nb) {
    const int L = r.len, rows = L + 2 * kHalo, co = r.cout, ci = r.cin, pad = rp.conv1.k / 2;
    gemm(nb, 1, r.film, w + rp.film.b, p(condm), 1, 0, 0, lay.cond_dim, p(film), 1, 0, 0, 2 * co, false);
    gemm(nb, L, r.c1, w + rp.conv1.b, x, rows, kHalo - pad, 1, ci, p(r.f), rows, kHalo, 1, co, false);
    gn_mish(p(r.f), nb, L, co, rp.gn1);
    for (int b = 0; b < nb; ++b) {
      const float* e = p(film) + static_cast<std::size_t>(b) * 2 * co;
      float* s = p(r.f) + (static_cast<std::size_t>(b) * rows + kHalo) * co;
      for (int t = 0; t < L; ++t)
        for (int j = 0; j < co; ++j) s[t * co + j] = e[j] * s[t * co + j] + e[co + j];
    }
    gemm(nb, L, r.c2, w + rp.conv2.b, p(r.f), rows, kHalo - pad, 1, co, p(r.out), rows, kHalo, 1, co, false);
    gn_mish(p(r.out), nb, L, co, rp.gn2);
    if (rp.res.out > 0) {
      gemm(nb, L, r.res, w + rp.res.b, x, rows, kHalo, 1, ci, p(r.out), rows, kHalo, 1, co, true);
    } else {
      for (int b = 0; b < nb; ++b) {
        const std::size_t o = (static_cast<std::size_t>(b) * rows + kHalo) * co;
        for (std::size_t i = 0; i < static_cast<std::size_t>(L) * co; ++i) p(r.out)[o + i] += x[o + i];
      }
    }
  }
};

UnetInfer::UnetInfer(const UnetLayout& layout) : impl_(std::make_unique<Impl>()) {
  impl_->lay = layout;
  const int half = layout.config.embed_dim / 2;
  const double scale = std::log(10000.0) / (half - 1);
  for (int i = 0; i < half; ++i) impl_->freqs.push_back(static_cast<float>(std::exp(-scale * i)));
}
UnetInfer::~UnetInfer() = default;
UnetInfer::UnetInfer(UnetInfer&&) noexcept = default;
UnetInfer& UnetInfer::operator=(UnetInfer&&) noexcept = default;

void UnetInfer::prepare(const float* params, bool bf16) {
  impl_->pack_all(params);
  impl_->bf16 = bf16;
  if (bf16) {
    impl_->pack16.resize(impl_->pack.size());
    ops::to_bf16(impl_->pack16.data(), impl_->pack.data(), impl_->pack.size());
  }
}

void UnetInfer::reserve(int batch, int horizon) {
  const int levels = static_cast<int>(impl_->lay.config.down_dims.size());
  core::check(batch > 0 && horizon > 0 && horizon % (1 << (levels - 1)) == 0,
              "UnetInfer::reserve: horizon must be a positive multiple of 2^(levels-1)");
  if (batch <= impl_->cap && horizon == impl_->horizon) return;
  core::check(!impl_->down.empty(), "UnetInfer::reserve: call prepare() first");
  impl_->plan(std::max(batch, impl_->cap), horizon);
}

void UnetInfer::forward(const float* x, std::span<const std::int32_t> t, const float* cond_in, int nb, float* out) {
  Impl& m = *impl_;
  core::check(m.w != nullptr && nb > 0 && nb <= m.cap, "UnetInfer::forward: prepare() and reserve() first");
  // Flush denormals for the pass (restored on return): Mish of very negative pre-activations and
  // the products that follow reach the subnormal range, where every multiply takes a microcode
  // assist; values below 1.2e-38 are noise for the noise prediction.
  struct Ftz {
    unsigned saved = _mm_getcsr();
    Ftz() { _mm_setcsr(saved | 0x8040u); }  // FTZ | DAZ
    ~Ftz() { _mm_setcsr(saved); }
  } ftz;
  core::check(t.size() == 1 || t.size() == static_cast<std::size_t>(nb),
              "UnetInfer::forward: t must be (1) or (batch)");
  const auto& c = m.lay.config;
  const float* w = m.w;
  const int e = c.embed_dim, half = e / 2, H = m.horizon, A = c.input_dim, G = c.global_cond_dim, cd = m.lay.cond_dim;
  const int rows0 = H + 2 * kHalo;
  for (int b = 0; b < nb; ++b)
    std::memcpy(m.p(m.x_in) + (static_cast<std::size_t>(b) * rows0 + kHalo) * A,
                x + static_cast<std::size_t>(b) * H * A, static_cast<std::size_t>(H) * A * sizeof(float));
  for (int b = 0; b < nb; ++b) {
    const float tv = static_cast<float>(t.size() == 1 ? t[0] : t[static_cast<std::size_t>(b)]);
    float* row = m.p(m.emb0) + static_cast<std::size_t>(b) * e;
    for (int i = 0; i < half; ++i) {
      const float arg = tv * m.freqs[static_cast<std::size_t>(i)];
      row[i] = std::sin(arg);
      row[half + i] = std::cos(arg);
    }
  }
  m.gemm(nb, 1, m.emb1, w + m.lay.emb1.b, m.p(m.emb0), 1, 0, 0, e, m.p(m.e1), 1, 0, 0, 4 * e, false);
  ops::mish_fwd(m.p(m.e1), m.p(m.e1), static_cast<std::size_t>(nb) * 4 * e);
  m.gemm(nb, 1, m.emb2, w + m.lay.emb2.b, m.p(m.e1), 1, 0, 0, 4 * e, m.p(m.e2), 1, 0, 0, e, false);
  for (int b = 0; b < nb; ++b) {
    float* row = m.p(m.cond) + static_cast<std::size_t>(b) * cd;
    std::memcpy(row, m.p(m.e2) + static_cast<std::size_t>(b) * e, e * sizeof(float));
    if (G > 0) std::memcpy(row + e, cond_in + static_cast<std::size_t>(b) * G, G * sizeof(float));
  }
  ops::mish_fwd(m.p(m.condm), m.p(m.cond), static_cast<std::size_t>(nb) * cd);

  const int levels = static_cast<int>(c.down_dims.size());
  const float* h = m.p(m.x_in);
  int len = H;
  for (int l = 0; l < levels; ++l) {
    m.res_forward(m.lay.down[2 * l], m.down[2 * l], h, nb);
    m.res_forward(m.lay.down[2 * l + 1], m.down[2 * l + 1], m.p(m.down[2 * l].out), nb);
    h = m.p(m.down[2 * l + 1].out);
    if (l + 1 < levels) {
      const int ch = c.down_dims[l], rows = len + 2 * kHalo, lout = len / 2;
      // Output t reads input rows 2t − 1 … 2t + 1, i.e. padded rows kHalo − 1 + 2t onwards.
      m.gemm(nb, lout, m.ds[l], w + m.lay.downsample[l].b, h, rows, kHalo - 1, 2, ch, m.p(m.ds_out[l]),
             lout + 2 * kHalo, kHalo, 1, ch, false);
      len = lout;
      h = m.p(m.ds_out[l]);
    }
  }
  m.res_forward(m.lay.mid[0], m.mid[0], h, nb);
  m.res_forward(m.lay.mid[1], m.mid[1], m.p(m.mid[0].out), nb);
  h = m.p(m.mid[1].out);
  for (int u = 0; u + 1 < levels; ++u) {
    const auto& skip = m.down[2 * (levels - 1 - u) + 1];
    const int c1 = m.lay.up[2 * u].conv1.in / 2, rows = len + 2 * kHalo;
    float* dst = m.p(m.cat[u]);
    for (int b = 0; b < nb; ++b)
      for (int t2 = 0; t2 < len; ++t2) {
        const std::size_t r = static_cast<std::size_t>(b) * rows + kHalo + t2;
        std::memcpy(dst + r * 2 * c1, h + r * c1, c1 * sizeof(float));
        std::memcpy(dst + r * 2 * c1 + c1, m.p(skip.out) + r * c1, c1 * sizeof(float));
      }
    m.res_forward(m.lay.up[2 * u], m.up[2 * u], dst, nb);
    m.res_forward(m.lay.up[2 * u + 1], m.up[2 * u + 1], m.p(m.up[2 * u].out), nb);
    h = m.p(m.up[2 * u + 1].out);
    const int ch = m.lay.upsample[u].out, orows = 2 * len + 2 * kHalo;
    const float* bias = w + m.lay.upsample[u].b;
    // Even outputs 2u read rows u−1, u (padded kHalo − 1 + u); odd outputs 2u+1 read u, u+1.
    m.gemm(nb, len, m.us_even[u], bias, h, rows, kHalo - 1, 1, ch, m.p(m.us_out[u]), orows, kHalo, 2, ch, false);
    m.gemm(nb, len, m.us_odd[u], bias, h, rows, kHalo, 1, ch, m.p(m.us_out[u]), orows, kHalo + 1, 2, ch, false);
    len *= 2;
    h = m.p(m.us_out[u]);
  }
  const int d0 = c.down_dims[0], rows = H + 2 * kHalo, pad = m.lay.final_conv.k / 2;
  m.gemm(nb, H, m.fconv, w + m.lay.final_conv.b, h, rows, kHalo - pad, 1, d0, m.p(m.fa), H, 0, 1, d0, false);
  for (int b = 0; b < nb; ++b) {
    float* s = m.p(m.fa) + static_cast<std::size_t>(b) * H * d0;
    ops::gn_fwd(s, m.gn_mean, m.gn_rstd, s, w + m.lay.final_gn.w, w + m.lay.final_gn.b, 1, H, d0, c.groups);
    ops::mish_fwd(s, s, static_cast<std::size_t>(H) * d0);
  }
  m.gemm(nb, H, m.fout, w + m.lay.final_out.b, m.p(m.fa), H, 0, 1, d0, out, H, 0, 1, A, false);
}

}  // namespace mimic::policies
