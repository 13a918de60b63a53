module;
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

// The U-Net's forward and backward passes over one arena. Every activation a backward pass needs
// is a node with its own offset; each node also has a gradient buffer of the same size, into which
// its consumers accumulate. reserve() sizes the arena once; forward/backward only index into it.
namespace mimic::policies {

namespace ops = unet_ops;

template <class T>
struct UnetGraphT<T>::Impl {
  struct Block {  // offsets into the arena, for one ConditionalResidualBlock1D
    std::size_t h1, y1, a1, f, h2, y2, out, g, m1, r1, m2, r2, e;
    int len = 0, cin = 0, cout = 0;
    std::size_t in = 0, gin = 0;  // the producer's activation and gradient
    bool has_in_grad = true;
  };

  UnetLayout lay;
  int cap = 0, horizon = 0, batch = 0;
  std::vector<T> arena;
  std::vector<Block> down, mid, up;
  std::vector<std::size_t> ds_out, ds_g, us_out, us_g, cat, cat_g;
  std::size_t x_in = 0, g_x = 0, emb0 = 0, e1 = 0, e1m = 0, e2 = 0, cond = 0, condm = 0, g_condm = 0, g_e = 0;
  std::size_t fc = 0, fy = 0, fa = 0, fm = 0, fr = 0, g_fa = 0, g_h_final = 0;
  std::vector<std::size_t> cat_prev_g;  // gradient node of the tensor concatenated first in up level u
  std::size_t tmp1 = 0, tmp2 = 0, tmp3 = 0, sa = 0, sda = 0, de = 0;
  std::size_t pk = 0, dwk = 0;  // a same-padded conv's tap-major weight and weight gradient
  std::vector<float> freqs;     // (E/2) sinusoid frequencies (computed in double, stored as float like PyTorch)
  std::size_t fin_in = 0;       // the final conv block's input

  T* p(std::size_t off) { return arena.data() + off; }

  void plan(int b, int h) {
    const auto& c = lay.config;
    const int levels = static_cast<int>(c.down_dims.size());
    const int g = c.groups;
    std::size_t used = 0, max_blc = 0, max_col = 0, max_w = 0;
    auto take = [&](std::size_t n) {
      const std::size_t o = used;
      used += (n + 15) / 16 * 16;
      return o;
    };
    auto note_conv = [&](int len, int cin, int k, int stride, int pad) {
      const int lout = ops::conv_out_len(len, k, stride, pad);
      max_col = std::max(max_col, static_cast<std::size_t>(b) * lout * cin * k);
    };
    const std::size_t B = static_cast<std::size_t>(b);
    x_in = take(B * h * c.input_dim);
    g_x = take(B * h * c.input_dim);
    const int e = c.embed_dim;
    emb0 = take(B * e);
    e1 = take(B * 4 * e);
    e1m = take(B * 4 * e);
    e2 = take(B * e);
    cond = take(B * lay.cond_dim);
    condm = take(B * lay.cond_dim);
    g_condm = take(B * lay.cond_dim);
    g_e = take(B * 4 * e);
    int max_c = 0;
    auto block = [&](const ResBlockParams& rp, int len) {
      Block k;
      k.len = len;
      k.cin = rp.conv1.in;
      k.cout = rp.conv1.out;
      const std::size_t n = B * len * k.cout;
      k.h1 = take(n);
      k.y1 = take(n);
      k.a1 = take(n);
      k.f = take(n);
      k.h2 = take(n);
      k.y2 = take(n);
      k.out = take(n);
      k.g = take(n);
      k.m1 = take(B * g);
      k.r1 = take(B * g);
      k.m2 = take(B * g);
      k.r2 = take(B * g);
      k.e = take(B * 2 * k.cout);
      max_blc = std::max({max_blc, n, B * len * k.cin});
      max_c = std::max(max_c, k.cout);
      max_w = std::max({max_w, static_cast<std::size_t>(rp.conv1.k) * k.cin * k.cout,
                        static_cast<std::size_t>(rp.conv2.k) * k.cout * k.cout});
      return k;
    };
    down.clear();
    mid.clear();
    up.clear();
    ds_out.clear();
    ds_g.clear();
    us_out.clear();
    us_g.clear();
    cat.clear();
    cat_g.clear();
    cat_prev_g.assign(static_cast<std::size_t>(levels), 0);
    int len = h;
    for (int l = 0; l < levels; ++l) {
      down.push_back(block(lay.down[2 * l], len));
      down.push_back(block(lay.down[2 * l + 1], len));
      if (l + 1 < levels) {
        const int ch = c.down_dims[l];
        note_conv(len, ch, 3, 2, 1);
        len = ops::conv_out_len(len, 3, 2, 1);
        ds_out.push_back(take(B * len * ch));
        ds_g.push_back(take(B * len * ch));
      }
    }
    mid.push_back(block(lay.mid[0], len));
    mid.push_back(block(lay.mid[1], len));
    for (int u = 0; u + 1 < levels; ++u) {
      const int out_ch = lay.up[2 * u].conv1.in;  // 2·out
      cat.push_back(take(B * len * out_ch));
      cat_g.push_back(take(B * len * out_ch));
      max_blc = std::max(max_blc, B * len * out_ch);
      up.push_back(block(lay.up[2 * u], len));
      up.push_back(block(lay.up[2 * u + 1], len));
      const int ch = lay.upsample[u].out;
      max_col = std::max(max_col, B * len * ch * 4);
      len = (len - 1) * 2 - 2 + 4;
      us_out.push_back(take(B * len * ch));
      us_g.push_back(take(B * len * ch));
    }
    const int d0 = c.down_dims[0];
    max_w = std::max(max_w, static_cast<std::size_t>(lay.final_conv.k) * d0 * d0);
    fc = take(B * len * d0);
    fy = take(B * len * d0);
    fa = take(B * len * d0);
    fm = take(B * g);
    fr = take(B * g);
    g_fa = take(B * len * d0);
    g_h_final = take(B * len * d0);
    max_blc = std::max(max_blc, B * len * d0);
    tmp1 = take(max_blc);
    tmp2 = take(max_blc);
    tmp3 = take(max_blc);
    sa = take(max_col);
    sda = take(max_col);
    de = take(B * 2 * static_cast<std::size_t>(max_c));
    pk = take(max_w);
    dwk = take(max_w);
    arena.assign(used, T(0));
    cap = b;
    horizon = h;
  }

  void block_forward(const ResBlockParams& rp, Block& k, const T* w, std::size_t in, int nb) {
    k.in = in;
    const int L = k.len, co = k.cout, ci = k.cin, G = lay.config.groups;
    const std::size_t n = static_cast<std::size_t>(nb) * L * co;
    ops::same_conv_fwd(p(k.h1), p(in), w + rp.conv1.w, w + rp.conv1.b, nb, L, ci, co, rp.conv1.k, p(pk));
    ops::gn_fwd(p(k.y1), p(k.m1), p(k.r1), p(k.h1), w + rp.gn1.w, w + rp.gn1.b, nb, L, co, G, p(k.a1));
    // FiLM: e = Linear(Mish(cond)); the first `co` outputs scale, the next `co` shift (used as is).
    ops::linear_fwd(p(k.e), p(condm), w + rp.film.w, w + rp.film.b, nb, lay.cond_dim, 2 * co);
    ops::film_fwd(p(k.f), p(k.a1), p(k.e), nb, L, co);
    ops::same_conv_fwd(p(k.h2), p(k.f), w + rp.conv2.w, w + rp.conv2.b, nb, L, co, co, rp.conv2.k, p(pk));
    T* out = p(k.out);
    if (rp.res.out > 0)
      ops::conv_fwd(out, p(in), w + rp.res.w, w + rp.res.b, nb, L, ci, co, 1, 1, 0, p(sa));
    else
      std::memcpy(out, p(in), n * sizeof(T));
    ops::gn_fwd(p(k.y2), p(k.m2), p(k.r2), p(k.h2), w + rp.gn2.w, w + rp.gn2.b, nb, L, co, G, out, true);
  }

  void block_backward(const ResBlockParams& rp, Block& k, const T* w, T* gr, int nb) {
    const int L = k.len, co = k.cout, ci = k.cin, G = lay.config.groups;
    const std::size_t n = static_cast<std::size_t>(nb) * L * co;
    const T* dout = p(k.g);
    T* dx = k.has_in_grad ? p(k.gin) : nullptr;
    T* d1 = p(tmp1);
    T* d2 = p(tmp2);
    T* d3 = p(tmp3);
    ops::mish_bwd(d1, dout, p(k.y2), n);
    ops::gn_bwd(d2, gr + rp.gn2.w, gr + rp.gn2.b, d1, p(k.h2), p(k.m2), p(k.r2), w + rp.gn2.w, nb, L, co, G, true);
    ops::same_conv_bwd(d3, gr + rp.conv2.w, gr + rp.conv2.b, d2, p(k.f), w + rp.conv2.w, nb, L, co, co, rp.conv2.k,
                       p(pk), p(dwk), true);
    T* dE = p(de);
    ops::film_mish_bwd(d1, dE, d3, p(k.a1), p(k.y1), p(k.e), nb, L, co);
    ops::linear_bwd(p(g_condm), gr + rp.film.w, gr + rp.film.b, dE, p(condm), w + rp.film.w, nb, lay.cond_dim, 2 * co);
    ops::gn_bwd(d2, gr + rp.gn1.w, gr + rp.gn1.b, d1, p(k.h1), p(k.m1), p(k.r1), w + rp.gn1.w, nb, L, co, G, true);
    ops::same_conv_bwd(dx, gr + rp.conv1.w, gr + rp.conv1.b, d2, p(k.in), w + rp.conv1.w, nb, L, ci, co, rp.conv1.k,
                       p(pk), p(dwk));
    if (rp.res.out > 0) {
      ops::conv_bwd(dx, gr + rp.res.w, gr + rp.res.b, dout, p(k.in), w + rp.res.w, nb, L, ci, co, 1, 1, 0, p(sa),
                    p(sda));
    } else if (dx != nullptr) {
      for (std::size_t i = 0; i < n; ++i) dx[i] += dout[i];
    }
  }
};

template <class T>
UnetGraphT<T>::UnetGraphT(const UnetLayout& layout) : impl_(std::make_unique<Impl>()) {
  impl_->lay = layout;
  const int half = layout.config.embed_dim / 2;
  impl_->freqs.resize(static_cast<std::size_t>(half));
  const double scale = std::log(10000.0) / (half - 1);
  for (int i = 0; i < half; ++i) impl_->freqs[static_cast<std::size_t>(i)] = static_cast<float>(std::exp(-scale * i));
}

template <class T>
UnetGraphT<T>::~UnetGraphT() = default;
template <class T>
UnetGraphT<T>::UnetGraphT(UnetGraphT&&) noexcept = default;
template <class T>
UnetGraphT<T>& UnetGraphT<T>::operator=(UnetGraphT&&) noexcept = default;

template <class T>
int UnetGraphT<T>::batch() const {
  return impl_->batch;
}
template <class T>
int UnetGraphT<T>::horizon() const {
  return impl_->horizon;
}

template <class T>
void UnetGraphT<T>::reserve(int batch, int horizon) {
  const int levels = static_cast<int>(impl_->lay.config.down_dims.size());
  core::check(batch > 0 && horizon > 0 && horizon % (1 << (levels - 1)) == 0,
              "UnetGraph::reserve: horizon must be a positive multiple of 2^(levels-1)");
  if (batch <= impl_->cap && horizon == impl_->horizon) return;
  impl_->plan(std::max(batch, impl_->cap), horizon);
}

template <class T>
void UnetGraphT<T>::forward(const T* w, const T* x, std::span<const std::int32_t> t, const T* cond_in, int nb, T* out) {
  Impl& m = *impl_;
  core::check(nb > 0 && nb <= m.cap, "UnetGraph::forward: batch larger than reserve()");
  core::check(t.size() == 1 || t.size() == static_cast<std::size_t>(nb),
              "UnetGraph::forward: t must be (1) or (batch)");
  m.batch = nb;
  const auto& c = m.lay.config;
  const int e = c.embed_dim, half = e / 2, H = m.horizon, A = c.input_dim, G = c.global_cond_dim;
  std::memcpy(m.p(m.x_in), x, static_cast<std::size_t>(nb) * H * A * sizeof(T));
  for (int b = 0; b < nb; ++b) {
    const float tv = static_cast<float>(t.size() == 1 ? t[0] : t[static_cast<std::size_t>(b)]);
    T* row = m.p(m.emb0) + static_cast<std::size_t>(b) * e;
    for (int i = 0; i < half; ++i) {
      const float arg = tv * m.freqs[static_cast<std::size_t>(i)];  // float32 product as in PyTorch
      row[i] = static_cast<T>(std::sin(arg));
      row[half + i] = static_cast<T>(std::cos(arg));
    }
  }
  ops::linear_fwd(m.p(m.e1), m.p(m.emb0), w + m.lay.emb1.w, w + m.lay.emb1.b, nb, e, 4 * e);
  ops::mish_fwd(m.p(m.e1m), m.p(m.e1), static_cast<std::size_t>(nb) * 4 * e);
  ops::linear_fwd(m.p(m.e2), m.p(m.e1m), w + m.lay.emb2.w, w + m.lay.emb2.b, nb, 4 * e, e);
  const int cd = m.lay.cond_dim;
  for (int b = 0; b < nb; ++b) {
    T* row = m.p(m.cond) + static_cast<std::size_t>(b) * cd;
    std::memcpy(row, m.p(m.e2) + static_cast<std::size_t>(b) * e, e * sizeof(T));
    if (G > 0) std::memcpy(row + e, cond_in + static_cast<std::size_t>(b) * G, G * sizeof(T));
  }
  ops::mish_fwd(m.p(m.condm), m.p(m.cond), static_cast<std::size_t>(nb) * cd);

  const int levels = static_cast<int>(c.down_dims.size());
  std::size_t h = m.x_in, hg = m.g_x;
  bool h_has_grad = false;  // the network input's gradient is only wanted on request
  auto run = [&](const ResBlockParams& rp, typename Impl::Block& k) {
    k.gin = hg;
    k.has_in_grad = h_has_grad;
    m.block_forward(rp, k, w, h, nb);
    h = k.out;
    hg = k.g;
    h_has_grad = true;
  };
  int len = H;
  for (int l = 0; l < levels; ++l) {
    run(m.lay.down[2 * l], m.down[2 * l]);
    run(m.lay.down[2 * l + 1], m.down[2 * l + 1]);
    if (l + 1 < levels) {
      const auto& dp = m.lay.downsample[l];
      ops::conv_fwd(m.p(m.ds_out[l]), m.p(h), w + dp.w, w + dp.b, nb, len, dp.in, dp.out, 3, 2, 1, m.p(m.sa));
      len = ops::conv_out_len(len, 3, 2, 1);
      h = m.ds_out[l];
      hg = m.ds_g[l];
    }
  }
  run(m.lay.mid[0], m.mid[0]);
  run(m.lay.mid[1], m.mid[1]);
  for (int u = 0; u + 1 < levels; ++u) {
    const auto& skip = m.down[2 * (levels - 1 - u) + 1];
    const int c1 = m.lay.up[2 * u].conv1.in / 2;
    T* dst = m.p(m.cat[u]);
    for (std::size_t r = 0; r < static_cast<std::size_t>(nb) * len; ++r) {
      std::memcpy(dst + r * 2 * c1, m.p(h) + r * c1, c1 * sizeof(T));
      std::memcpy(dst + r * 2 * c1 + c1, m.p(skip.out) + r * c1, c1 * sizeof(T));
    }
    m.cat_prev_g[u] = hg;
    h = m.cat[u];
    hg = m.cat_g[u];
    run(m.lay.up[2 * u], m.up[2 * u]);
    run(m.lay.up[2 * u + 1], m.up[2 * u + 1]);
    const auto& upp = m.lay.upsample[u];
    ops::convt_fwd(m.p(m.us_out[u]), m.p(h), w + upp.w, w + upp.b, nb, len, upp.in, upp.out, 4, 2, 1, m.p(m.sa));
    len = (len - 1) * 2 - 2 + 4;
    h = m.us_out[u];
    hg = m.us_g[u];
  }
  m.g_h_final = hg;
  const int d0 = c.down_dims[0];
  const auto& fcp = m.lay.final_conv;
  ops::same_conv_fwd(m.p(m.fc), m.p(h), w + fcp.w, w + fcp.b, nb, len, d0, d0, fcp.k, m.p(m.pk));
  ops::gn_fwd(m.p(m.fy), m.p(m.fm), m.p(m.fr), m.p(m.fc), w + m.lay.final_gn.w, w + m.lay.final_gn.b, nb, len, d0,
              c.groups, m.p(m.fa));
  m.fin_in = h;
  ops::conv_fwd(out, m.p(m.fa), w + m.lay.final_out.w, w + m.lay.final_out.b, nb, len, d0, A, 1, 1, 0, m.p(m.sa));
}

template <class T>
void UnetGraphT<T>::backward(const T* w, T* gr, const T* dout, T* dx) {
  Impl& m = *impl_;
  const int nb = m.batch;
  core::check(nb > 0, "UnetGraph::backward: call forward() first");
  const auto& c = m.lay.config;
  const int levels = static_cast<int>(c.down_dims.size());
  const int H = m.horizon, A = c.input_dim, d0 = c.down_dims[0], e = c.embed_dim, cd = m.lay.cond_dim;
  const std::size_t B = static_cast<std::size_t>(nb);
  auto zero = [&](std::size_t off, std::size_t n) { std::fill(m.p(off), m.p(off) + n, T(0)); };
  for (auto* list : {&m.down, &m.mid, &m.up})
    for (auto& k : *list) zero(k.g, B * k.len * k.cout);
  for (int l = 0; l + 1 < levels; ++l) {
    zero(m.ds_g[l], B * (H >> (l + 1)) * c.down_dims[l]);
    const int lu = H >> (levels - 1 - l - 1);  // length after up level l
    zero(m.us_g[l], B * lu * m.lay.upsample[l].out);
    zero(m.cat_g[l], B * (H >> (levels - 1 - l)) * m.lay.up[2 * l].conv1.in);
  }
  zero(m.g_condm, B * cd);
  zero(m.g_x, B * H * A);
  m.down[0].has_in_grad = dx != nullptr;

  // final_conv: Conv1dBlock(d0, d0, k) then Conv1d(d0, A, 1).
  zero(m.g_fa, B * H * d0);
  ops::conv_bwd(m.p(m.g_fa), gr + m.lay.final_out.w, gr + m.lay.final_out.b, dout, m.p(m.fa), w + m.lay.final_out.w, nb,
                H, d0, A, 1, 1, 0, m.p(m.sa), m.p(m.sda));
  ops::mish_bwd(m.p(m.tmp1), m.p(m.g_fa), m.p(m.fy), B * H * d0);
  ops::gn_bwd(m.p(m.tmp2), gr + m.lay.final_gn.w, gr + m.lay.final_gn.b, m.p(m.tmp1), m.p(m.fc), m.p(m.fm), m.p(m.fr),
              w + m.lay.final_gn.w, nb, H, d0, c.groups, true);
  const auto& fcp = m.lay.final_conv;
  ops::same_conv_bwd(m.p(m.g_h_final), gr + fcp.w, gr + fcp.b, m.p(m.tmp2), m.p(m.fin_in), w + fcp.w, nb, H, d0, d0,
                     fcp.k, m.p(m.pk), m.p(m.dwk));

  for (int u = levels - 2; u >= 0; --u) {
    auto& b1 = m.up[2 * u + 1];
    const auto& upp = m.lay.upsample[u];
    ops::convt_bwd(m.p(b1.g), gr + upp.w, gr + upp.b, m.p(m.us_g[u]), m.p(b1.out), w + upp.w, nb, b1.len, upp.in,
                   upp.out, 4, 2, 1, m.p(m.sa));
    m.block_backward(m.lay.up[2 * u + 1], b1, w, gr, nb);
    m.block_backward(m.lay.up[2 * u], m.up[2 * u], w, gr, nb);
    // Split the concatenation's gradient: the first half flows back up the path, the second to the skip.
    auto& skip = m.down[2 * (levels - 1 - u) + 1];
    const int c1 = m.lay.up[2 * u].conv1.in / 2;
    const T* src = m.p(m.cat_g[u]);
    T* prev = m.p(m.cat_prev_g[u]);
    T* sk = m.p(skip.g);
    for (std::size_t r = 0; r < B * b1.len; ++r)
      for (int j = 0; j < c1; ++j) {
        prev[r * c1 + j] += src[r * 2 * c1 + j];
        sk[r * c1 + j] += src[r * 2 * c1 + c1 + j];
      }
  }
  m.block_backward(m.lay.mid[1], m.mid[1], w, gr, nb);
  m.block_backward(m.lay.mid[0], m.mid[0], w, gr, nb);
  for (int l = levels - 1; l >= 0; --l) {
    auto& b1 = m.down[2 * l + 1];
    if (l + 1 < levels) {
      const auto& dp = m.lay.downsample[l];
      ops::conv_bwd(m.p(b1.g), gr + dp.w, gr + dp.b, m.p(m.ds_g[l]), m.p(b1.out), w + dp.w, nb, b1.len, dp.in, dp.out,
                    3, 2, 1, m.p(m.sa), m.p(m.sda));
    }
    m.block_backward(m.lay.down[2 * l + 1], b1, w, gr, nb);
    m.block_backward(m.lay.down[2 * l], m.down[2 * l], w, gr, nb);
  }

  // Conditioning: cond = [step embedding | global cond]; only the embedding has parameters behind it.
  T* gc = m.p(m.g_condm);
  T* de2 = m.p(m.tmp1);
  for (std::size_t b = 0; b < B; ++b) ops::mish_bwd(de2 + b * e, gc + b * cd, m.p(m.cond) + b * cd, e);
  zero(m.g_e, B * 4 * e);
  ops::linear_bwd(m.p(m.g_e), gr + m.lay.emb2.w, gr + m.lay.emb2.b, de2, m.p(m.e1m), w + m.lay.emb2.w, nb, 4 * e, e);
  ops::mish_bwd(m.p(m.g_e), m.p(m.g_e), m.p(m.e1), B * 4 * e);
  ops::linear_bwd<T>(nullptr, gr + m.lay.emb1.w, gr + m.lay.emb1.b, m.p(m.g_e), m.p(m.emb0), w + m.lay.emb1.w, nb, e,
                     4 * e);
  if (dx != nullptr) std::memcpy(dx, m.p(m.g_x), B * H * A * sizeof(T));
}

template class UnetGraphT<float>;
template class UnetGraphT<double>;

}  // namespace mimic::policies
