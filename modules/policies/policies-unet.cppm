module;
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>
export module mimic.policies:unet;
import mimic.core;
import mimic.nn;

// ConditionalUnet1D (docs/algorithms.md §6.3) as one ParamSet under the reference state_dict names, and a
// compute graph (UnetGraphT) that runs it forward and backward with preallocated buffers.
// Activations are kept channels-last, (batch, length, channels), so the network's input and output
// (B, T_p, A) need no transpose and a convolution is one GEMM over an im2col matrix.
export namespace mimic::policies {

/// Architecture of a ConditionalUnet1D. Defaults are MS-DP's ([64, 128, 256], E 64, kernel 5).
struct UnetConfig {
  int input_dim = 2;                            // A: action dimension (channels of the sample)
  int global_cond_dim = 0;                      // G = obs_horizon · obs_dim
  int embed_dim = 64;                           // E: diffusion step embedding
  std::vector<int> down_dims = {64, 128, 256};  // channel widths per level
  int kernel = 5;                               // residual-block conv kernel
  int groups = 8;                               // GroupNorm groups
};

/// Checks a config (positive sizes, E even, every width divisible by groups, ≥ 2 levels).
core::Expected<void> validate(const UnetConfig& config);

/// The reference parameter count, computed from the formula of docs/algorithms.md §6.3 (not from a ParamSet).
std::int64_t unet_param_count(const UnetConfig& config);

/// Offsets of one layer's weight and bias in the parameter slab.
struct LayerParams {
  std::size_t w = 0;  // first float of the weight
  std::size_t b = 0;  // first float of the bias
  int in = 0;         // input features / channels
  int out = 0;        // output features / channels
  int k = 1;          // kernel size (1 for Linear and GroupNorm)
};

/// ConditionalResidualBlock1D: conv–GN–Mish, FiLM (scale, bias), conv–GN–Mish, + residual.
struct ResBlockParams {
  LayerParams conv1, gn1, conv2, gn2, film, res;  // res.out == 0 when the residual is the identity
};

/// Where every layer lives in the slab, in forward order.
struct UnetLayout {
  UnetConfig config;
  int cond_dim = 0;                     // E + G
  LayerParams emb1, emb2;               // step encoder Linear(E, 4E), Linear(4E, E)
  std::vector<ResBlockParams> down;     // 2 per level
  std::vector<LayerParams> downsample;  // levels − 1 (Conv1d k3 s2 p1)
  std::vector<ResBlockParams> mid;      // 2
  std::vector<ResBlockParams> up;       // 2 per up level (levels − 1 of them)
  std::vector<LayerParams> upsample;    // ConvTranspose1d k4 s2 p1, one per up level
  LayerParams final_conv, final_gn, final_out;
};

/// The noise-prediction network ε_θ(x_t, t, cond) with its parameters.
class ConditionalUnet1D {
 public:
  /// Adds every parameter (zeros) under the reference names; aborts on an invalid config.
  explicit ConditionalUnet1D(const UnetConfig& config);
  /// PyTorch default initialisation (Linear, Conv1d, ConvTranspose1d, GroupNorm) in slab order.
  void init(core::Rng& rng);

  /// The architecture.
  [[nodiscard]] const UnetConfig& config() const { return layout_.config; }
  /// Offsets of each layer.
  [[nodiscard]] const UnetLayout& layout() const { return layout_; }
  /// All parameters.
  [[nodiscard]] nn::ParamSet& params() { return params_; }
  /// All parameters, read-only.
  [[nodiscard]] const nn::ParamSet& params() const { return params_; }

 private:
  UnetLayout layout_;
  nn::ParamSet params_;
};

/// Forward and backward of a ConditionalUnet1D for up to `batch` samples of length `horizon`
/// (divisible by 4), computing in T (float for training and inference, double for gradient
/// checks). All buffers are allocated by reserve(); forward() and backward() never allocate.
/// Parameters and gradients are raw slabs in the layout's offsets (nn::ParamSet::values()).
template <class T>
class UnetGraphT {
 public:
  /// A graph for `layout` (copied), with no buffers yet.
  explicit UnetGraphT(const UnetLayout& layout);
  /// Sizes every buffer for `batch` samples of `horizon` steps (allocates only when growing).
  void reserve(int batch, int horizon);
  /// out (B, H, A) = ε_θ(x (B, H, A), t (B), cond (B, G)); keeps the activations for backward().
  void forward(const T* params, const T* x, std::span<const std::int32_t> t, const T* cond, int batch, T* out);
  /// grads (slab) += ∂(Σ dout·out)/∂θ for the last forward(); `dx` (B, H, A), when non-null,
  /// receives the input gradient (overwritten).
  void backward(const T* params, T* grads, const T* dout, T* dx = nullptr);
  /// Samples the last forward() ran on.
  [[nodiscard]] int batch() const;
  /// Horizon the buffers are sized for.
  [[nodiscard]] int horizon() const;

  ~UnetGraphT();
  UnetGraphT(UnetGraphT&&) noexcept;
  UnetGraphT& operator=(UnetGraphT&&) noexcept;
  UnetGraphT(const UnetGraphT&) = delete;
  UnetGraphT& operator=(const UnetGraphT&) = delete;

 private:
  struct Impl;  // buffers and the layer code (policies-unet_graph.cpp)
  std::unique_ptr<Impl> impl_;
};

extern template class UnetGraphT<float>;
extern template class UnetGraphT<double>;

/// The float graph training uses.
using UnetGraph = UnetGraphT<float>;

/// The no-grad float32 forward pass acting uses: weights packed once by prepare() into 32-column
/// panels, every convolution one GEMM over zero-padded channels-last buffers (the im2col rows are
/// the buffer itself), ConvTranspose1d as two interleaved kernel-2 convolutions, GroupNorm, Mish
/// and FiLM fused in place. Computes what UnetGraph::forward computes (up to float rounding);
/// forward() never allocates after reserve().
class UnetInfer {
 public:
  /// An inference pass for `layout` (copied); nothing packed yet.
  explicit UnetInfer(const UnetLayout& layout);
  /// Packs the weights of `params` (the slab); call again whenever they change. With `bf16` the
  /// packed weights are rounded to bfloat16 (half the bytes streamed per forward; activations,
  /// biases, GroupNorm and accumulation stay float32).
  void prepare(const float* params, bool bf16 = false);
  /// Sizes the buffers for `batch` samples of `horizon` steps (allocates only when growing).
  void reserve(int batch, int horizon);
  /// out (B, H, A) = ε_θ(x, t, cond) with the weights last given to prepare().
  void forward(const float* x, std::span<const std::int32_t> t, const float* cond, int batch, float* out);

  ~UnetInfer();
  UnetInfer(UnetInfer&&) noexcept;
  UnetInfer& operator=(UnetInfer&&) noexcept;
  UnetInfer(const UnetInfer&) = delete;
  UnetInfer& operator=(const UnetInfer&) = delete;

 private:
  struct Impl;  // policies-unet_infer.cpp
  std::unique_ptr<Impl> impl_;
};

}  // namespace mimic::policies

// Module-internal layer kernels over channels-last buffers (B, L, C), instantiated for float and
// double in policies-unet_ops.cpp. Forward kernels overwrite their output; backward kernels ADD
// into dw/db and into dx (dx may be null to skip it).
namespace mimic::policies::unet_ops {

// out (n, out) = x (n, in) · wᵀ + b, w (out, in).
template <class T>
void linear_fwd(T* out, const T* x, const T* w, const T* b, int n, int in, int out_dim);
template <class T>
void linear_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int n, int in, int out_dim);

// Conv1d, weight (cout, cin, k), zero padding; out (B, Lout, cout). scratch: (B·Lout, cin·k).
int conv_out_len(int len, int k, int stride, int pad);
template <class T>
void conv_fwd(T* out, const T* x, const T* w, const T* b, int batch, int len, int cin, int cout, int k, int stride,
              int pad, T* scratch);
// scratch_a and scratch_da: (B·Lout, cin·k) each.
template <class T>
void conv_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout, int k,
              int stride, int pad, T* scratch_a, T* scratch_da);

// Stride-1 Conv1d with odd k and padding k/2 (the residual blocks' and the final block's), one GEMM
// per output position over its valid taps (policies-unet_conv.cpp). pk and dwk: (k·cin·cout) each.
// The backward overwrites dx instead of adding when `overwrite_dx`.
template <class T>
void same_conv_fwd(T* out, const T* x, const T* w, const T* b, int batch, int len, int cin, int cout, int k, T* pk);
template <class T>
void same_conv_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout,
                   int k, T* pk, T* dwk, bool overwrite_dx = false);

// ConvTranspose1d, weight (cin, cout, k); out (B, (L−1)·stride − 2·pad + k, cout). scratch: (B·L, cout·k).
template <class T>
void convt_fwd(T* out, const T* x, const T* w, const T* b, int batch, int len, int cin, int cout, int k, int stride,
               int pad, T* scratch);
template <class T>
void convt_bwd(T* dx, T* dw, T* db, const T* dout, const T* x, const T* w, int batch, int len, int cin, int cout, int k,
               int stride, int pad, T* scratch);

// GroupNorm over (B, L, C) with G groups of C/G channels; mean/rstd (B, G). When `act` is non-null
// the same pass also writes mish(y) to it (act_add: adds it), saving a pass over the activation.
// gn_bwd overwrites dx instead of adding when `overwrite`.
template <class T>
void gn_fwd(T* y, T* mean, T* rstd, const T* x, const T* gamma, const T* beta, int batch, int len, int c, int g,
            T* act = nullptr, bool act_add = false);
template <class T>
void gn_bwd(T* dx, T* dgamma, T* dbeta, const T* dy, const T* x, const T* mean, const T* rstd, const T* gamma,
            int batch, int len, int c, int g, bool overwrite = false);

// FiLM over (B, L, C): f = e[b, c]·a + e[b, C + c], e (B, 2C). The backward overwrites de and
// dy = df·e[b, c]·mish'(y), the gradient through the Mish that produced a = mish(y) (dy may alias df).
template <class T>
void film_fwd(T* f, const T* a, const T* e, int batch, int len, int c);
template <class T>
void film_mish_bwd(T* dy, T* de, const T* df, const T* a, const T* y, const T* e, int batch, int len, int c);

// y = mish(x); dx = dy·mish'(x) (overwrites; dx may alias dy).
template <class T>
void mish_fwd(T* y, const T* x, std::size_t n);
template <class T>
void mish_bwd(T* dx, const T* dy, const T* x, std::size_t n);

// Inference GEMM over row pointers: c[r][0..n) (+)= Σ_p a[r][p]·B[p][·] + bias, with B (k x n)
// packed by pack_b into panels of kPanel columns (each panel k x kPanel, zero-padded past n).
inline constexpr int kPanel = 32;
std::size_t packed_size(int k, int n);
// Packs B where element (p, j) is src[p·rs + j·cs].
void pack_b(float* dst, const float* src, int k, int n, std::ptrdiff_t rs, std::ptrdiff_t cs);
void gemm_rows(int m, int n, int k, const float* const* a, const float* bp, const float* bias, float* const* c,
               bool accumulate);
// The same with bf16 panels (weights rounded to bfloat16, widened to float32 in the kernel).
void gemm_rows(int m, int n, int k, const float* const* a, const std::uint16_t* bp, const float* bias, float* const* c,
               bool accumulate);
// Rounds float32 to bfloat16 (nearest even).
void to_bf16(std::uint16_t* dst, const float* src, std::size_t n);

}  // namespace mimic::policies::unet_ops
