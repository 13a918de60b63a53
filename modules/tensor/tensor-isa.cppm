module;
#include <cstddef>
export module mimic.tensor:isa;

import :simd;

// Module-internal (not exported): the packed GEMM's kernel variants, one per vector ISA, chosen at
// run time (tensor-isa.cpp). The build's baseline ISA (cmake option MIMIC_ISA) only sets what the
// rest of the code may assume; the variants carry their own target attributes.

namespace mimic::tensor::simd {

// Fused into the final store of C: C = act(alpha·A'·B' + beta·C + bias), bias indexed by C's column.
template <class T>
struct Epilogue {
  const T* bias = nullptr;  // (n) or null
  bool relu = false;        // x < 0 → 0 (NaN stays NaN)
};

// One macro-kernel call: C block (mc x nc) from a packed A block (mc x kc, MR-tall slivers) and a
// packed B panel (kc x nc, NR-wide slivers).
template <class T>
struct MacroArgs {
  int mc = 0, nc = 0, kc = 0;
  const T* pa = nullptr;
  const T* pb = nullptr;
  T alpha{}, beta{};  // beta == 0: C is not read
  T* c = nullptr;
  Out o{};
  const T* bias = nullptr;  // at the block's first column; null unless this is the last k slice
  bool relu = false;
};

template <class T>
struct KernelSet {
  const char* name;
  int mr, nr;
  void (*macro)(const MacroArgs<T>&);
};

// The variant in use (first call: the best this CPU runs, or MIMIC_KERNELS if it names one).
template <class T>
const KernelSet<T>& kernels();

// C = alpha·A'·B' + beta·C (+ epilogue) through packed panels; any strides, m, n, k ≥ 1.
void gemm_packed(int m, int n, int k, float alpha, const float* a, Index a_rs, Index a_cs, const float* b, Index b_rs,
                 Index b_cs, float beta, float* c, Out o, const Epilogue<float>& epi);
void gemm_packed(int m, int n, int k, double alpha, const double* a, Index a_rs, Index a_cs, const double* b,
                 Index b_rs, Index b_cs, double beta, double* c, Out o, const Epilogue<double>& epi);

}  // namespace mimic::tensor::simd
