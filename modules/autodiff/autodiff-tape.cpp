module;
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>
module mimic.autodiff;

import mimic.core;
import mimic.tensor;

// The tape's storage and the reverse-pass driver. The arena is a list of blocks that are never
// freed or moved: a step allocates by bumping through them, rewind() goes back to the first, and a
// request that does not fit the rest of a block skips to the next one. The same sequence of
// requests therefore lands in the same places every step, and only the first (warm-up) step of a
// given graph ever allocates.

namespace mimic::autodiff {

namespace {
constexpr std::int64_t kBlockElems = std::int64_t(1) << 20;  // 4 MB of float per block by default
constexpr std::int64_t kAlignElems = 16;                     // keep every value 64-byte aligned (float)
}  // namespace

template <class T>
TapeOf<T>::TapeOf() = default;
template <class T>
TapeOf<T>::~TapeOf() = default;

template <class T>
void TapeOf<T>::rewind() {
  nodes_.clear();
  extra_inputs_.clear();
  indices_.clear();
  block_ = 0;
  used_ = 0;
  ++generation_;
  backward_done_ = false;
}

template <class T>
T* TapeOf<T>::alloc(std::int64_t n) {
  const std::size_t need = std::size_t((std::max<std::int64_t>(n, 1) + kAlignElems - 1) / kAlignElems * kAlignElems);
  while (block_ < blocks_.size()) {
    Block& b = blocks_[block_];
    if (used_ + need <= b.data.size()) {
      T* p = b.data.data() + used_;
      used_ += need;
      return p;
    }
    ++block_;
    used_ = 0;
  }
  blocks_.push_back(Block{std::vector<T>(std::max<std::size_t>(need, std::size_t(kBlockElems)))});
  block_ = blocks_.size() - 1;
  used_ = need;
  return blocks_.back().data.data();
}

template <class T>
std::size_t TapeOf<T>::arena_capacity() const {
  std::size_t n = 0;
  for (const Block& b : blocks_) n += b.data.size();
  return n;
}

template <class T>
Var TapeOf<T>::push(Node node) {
  core::check(nodes_.size() < std::size_t(INT32_MAX), "Tape: too many nodes");
  nodes_.push_back(node);
  return Var{std::int32_t(nodes_.size() - 1), generation_};
}

template <class T>
const typename TapeOf<T>::Node& TapeOf<T>::node(Var v) const {
  core::check(v.generation == generation_, "Tape: stale Var (made before the last rewind)");
  core::check(v.index >= 0 && std::size_t(v.index) < nodes_.size(), "Tape: Var does not name a node of this tape");
  return nodes_[std::size_t(v.index)];
}

template <class T>
View<const T> TapeOf<T>::val(std::int32_t index) const {
  const Node& n = nodes_[std::size_t(index)];
  return {n.value, n.shape};
}

template <class T>
View<T> TapeOf<T>::grad_of(std::int32_t index) const {
  if (index < 0) return {};
  const Node& n = nodes_[std::size_t(index)];
  if (!n.needs_grad) return {};
  return {n.grad, n.shape};
}

template <class T>
Var TapeOf<T>::input(View<const T> value) {
  Node n;
  n.op = Op::input;
  n.value = const_cast<T*>(value.data);  // never written: input nodes have no gradient and no kernel output
  n.shape = value.shape;
  return push(n);
}

template <class T>
Var TapeOf<T>::constant(Shape shape, T fill) {
  Node n;
  n.op = Op::input;
  n.shape = shape;
  n.value = alloc(shape.numel());
  std::fill(n.value, n.value + shape.numel(), fill);
  return push(n);
}

template <class T>
Var TapeOf<T>::param(View<const T> value, View<T> grad) {
  Node n;
  n.op = Op::param;
  n.value = const_cast<T*>(value.data);  // read only; the tape never writes a parameter's value
  n.shape = value.shape;
  if (grad.data != nullptr) {
    tensor::check_shapes(grad.shape.numel() == value.shape.numel(), "Tape::param", "grad and value sizes differ",
                         grad.shape, value.shape);
    n.grad = grad.data;
    n.needs_grad = true;
  }
  return push(n);
}

template <class T>
Var TapeOf<T>::leaf(View<const T> value) {
  Node n;
  n.op = Op::leaf;
  n.value = const_cast<T*>(value.data);
  n.shape = value.shape;
  n.needs_grad = true;
  return push(n);
}

template <class T>
void TapeOf<T>::backward(Var loss) {
  const Node& ln = node(loss);
  tensor::check_shapes(ln.shape.numel() == 1, "Tape::backward", "loss must have one element (loss, expected)", ln.shape,
                       Shape{});
  core::check(!backward_done_, "Tape::backward: already run on this graph (rewind() and rebuild first)");
  backward_done_ = true;
  const std::size_t last = std::size_t(loss.index);
  // Gradient buffers in forward order, so a reshape can alias the buffer of its (earlier) input.
  for (std::size_t i = 0; i <= last; ++i) {
    Node& n = nodes_[i];
    if (!n.needs_grad || n.op == Op::param) continue;
    if (n.op == Op::reshape) {
      n.grad = nodes_[std::size_t(n.in[0])].grad;
      continue;
    }
    n.grad = alloc(n.shape.numel());
    std::fill(n.grad, n.grad + n.shape.numel(), T(0));
  }
  if (!ln.needs_grad) return;  // nothing on the tape is differentiable
  nodes_[last].grad[0] += T(1);
  for (std::size_t i = last + 1; i-- > 0;) {
    const Node& n = nodes_[i];
    if (n.needs_grad) backward_node(n);
  }
}

template <class T>
View<const T> TapeOf<T>::value(Var v) const {
  const Node& n = node(v);
  return {n.value, n.shape};
}

template <class T>
T TapeOf<T>::item(Var v) const {
  const Node& n = node(v);
  tensor::check_shapes(n.shape.numel() == 1, "Tape::item", "value must have one element (value, expected)", n.shape,
                       Shape{});
  return n.value[0];
}

template <class T>
View<const T> TapeOf<T>::grad(Var v) const {
  const Node& n = node(v);
  core::check(n.needs_grad && n.grad != nullptr, "Tape::grad: no gradient (not differentiable, or before backward)");
  return {n.grad, n.shape};
}

template <class T>
const Shape& TapeOf<T>::shape(Var v) const {
  return node(v).shape;
}

template <class T>
bool TapeOf<T>::finite(Var v) const {
  return tensor::all_finite<T>(value(v));
}

template class TapeOf<float>;
template class TapeOf<double>;

}  // namespace mimic::autodiff
