module;
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <new>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.nn;

import mimic.core;

namespace mimic::nn {

namespace {
std::string shape_text(std::span<const int> shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}
}  // namespace

void ParamSet::AlignedDelete::operator()(float* p) const { ::operator delete[](p, std::align_val_t{64}); }

ParamSet::Slab ParamSet::allocate(std::size_t n) {
  // At least one element so values() of an empty set is still a valid pointer.
  const std::size_t len = n == 0 ? kParamAlign : n;
  float* p = static_cast<float*>(::operator new[](len * sizeof(float), std::align_val_t{64}));
  std::memset(p, 0, len * sizeof(float));
  return Slab(p);
}

ParamSet::ParamSet(const ParamSet& other) : infos_(other.infos_), size_(other.size_), capacity_(other.size_) {
  values_ = allocate(size_);
  grads_ = allocate(size_);
  if (size_ > 0) {
    std::memcpy(values_.get(), other.values_.get(), size_ * sizeof(float));
    std::memcpy(grads_.get(), other.grads_.get(), size_ * sizeof(float));
  }
}

ParamSet& ParamSet::operator=(const ParamSet& other) {
  if (this != &other) *this = ParamSet(other);
  return *this;
}

ParamSet::ParamSet(ParamSet&& other) noexcept
    : infos_(std::move(other.infos_)),
      values_(std::move(other.values_)),
      grads_(std::move(other.grads_)),
      size_(other.size_),
      capacity_(other.capacity_) {
  other.infos_.clear();
  other.size_ = 0;
  other.capacity_ = 0;
}

ParamSet& ParamSet::operator=(ParamSet&& other) noexcept {
  if (this != &other) {
    infos_ = std::move(other.infos_);
    values_ = std::move(other.values_);
    grads_ = std::move(other.grads_);
    size_ = other.size_;
    capacity_ = other.capacity_;
    other.infos_.clear();
    other.size_ = 0;
    other.capacity_ = 0;
  }
  return *this;
}

ParamId ParamSet::add(std::string_view name, std::span<const int> shape) {
  core::check(!name.empty(), "ParamSet::add: empty parameter name");
  if (!(!find(name).has_value())) [[unlikely]]
    core::fail("ParamSet::add: duplicate parameter name '" + std::string(name) + "'");
  if (!(!shape.empty())) [[unlikely]]
    core::fail("ParamSet::add: parameter '" + std::string(name) + "' has an empty shape");
  std::size_t n = 1;
  for (int d : shape) {
    if (!(d > 0)) [[unlikely]]
      core::fail("ParamSet::add: parameter '" + std::string(name) + "' has a non-positive dimension in shape " +
                 shape_text(shape));
    n *= static_cast<std::size_t>(d);
  }
  ParamInfo info;
  info.name = std::string(name);
  info.shape.assign(shape.begin(), shape.end());
  info.offset = (size_ + kParamAlign - 1) / kParamAlign * kParamAlign;
  info.size = n;
  const std::size_t new_size = info.offset + n;
  // Doubling keeps the total copy work linear in the final size: reallocating to the exact size
  // on every add made building the course's 65M-parameter U-Net take minutes.
  if (new_size > capacity_) reserve(std::max(new_size, 2 * capacity_));
  size_ = new_size;
  infos_.push_back(std::move(info));
  return ParamId{static_cast<std::uint32_t>(infos_.size() - 1)};
}

void ParamSet::reserve(std::size_t floats) {
  if (floats <= capacity_) return;
  // allocate() zeroes the new slabs, so the tail past size_ (future alignment gaps and
  // parameters) starts at zero as add() promises.
  Slab v = allocate(floats), g = allocate(floats);
  if (size_ > 0) {
    std::memcpy(v.get(), values_.get(), size_ * sizeof(float));
    std::memcpy(g.get(), grads_.get(), size_ * sizeof(float));
  }
  values_ = std::move(v);
  grads_ = std::move(g);
  capacity_ = floats;
}

ParamId ParamSet::add(std::string_view name, std::initializer_list<int> shape) {
  return add(name, std::span<const int>(shape.begin(), shape.size()));
}

std::size_t ParamSet::num_elements() const {
  std::size_t n = 0;
  for (const auto& i : infos_) n += i.size;
  return n;
}

const ParamInfo& ParamSet::info(ParamId id) const {
  core::check(id.index < infos_.size(), "ParamSet::info: ParamId out of range");
  return infos_[id.index];
}

std::optional<ParamId> ParamSet::find(std::string_view name) const {
  for (std::size_t i = 0; i < infos_.size(); ++i)
    if (infos_[i].name == name) return ParamId{static_cast<std::uint32_t>(i)};
  return std::nullopt;
}

std::span<float> ParamSet::values(ParamId id) {
  const ParamInfo& i = info(id);
  return {values_.get() + i.offset, i.size};
}
std::span<const float> ParamSet::values(ParamId id) const {
  const ParamInfo& i = info(id);
  return {values_.get() + i.offset, i.size};
}
std::span<float> ParamSet::grads(ParamId id) {
  const ParamInfo& i = info(id);
  return {grads_.get() + i.offset, i.size};
}
std::span<const float> ParamSet::grads(ParamId id) const {
  const ParamInfo& i = info(id);
  return {grads_.get() + i.offset, i.size};
}

void ParamSet::zero_grad() {
  if (size_ > 0) std::memset(grads_.get(), 0, size_ * sizeof(float));
}

void ParamSet::copy_values_from(const ParamSet& other) {
  if (!(other.infos_.size() == infos_.size())) [[unlikely]]
    core::fail("ParamSet::copy_values_from: " + std::to_string(infos_.size()) + " vs " +
               std::to_string(other.infos_.size()) + " parameters");
  for (std::size_t i = 0; i < infos_.size(); ++i)
    if (!(infos_[i].name == other.infos_[i].name && infos_[i].shape == other.infos_[i].shape)) [[unlikely]]
      core::fail("ParamSet::copy_values_from: parameter '" + infos_[i].name + "' " + shape_text(infos_[i].shape) +
                 " vs '" + other.infos_[i].name + "' " + shape_text(other.infos_[i].shape));
  if (size_ > 0) std::memcpy(values_.get(), other.values_.get(), size_ * sizeof(float));
}

bool ParamSet::all_finite() const {
  bool ok = true;
  for (std::size_t i = 0; i < size_; ++i) ok &= std::isfinite(values_[i]);
  return ok;
}

std::uint64_t ParamSet::hash() const {
  core::Hasher h;
  for (const auto& i : infos_) {
    h.update(i.name);
    for (int d : i.shape) h.update(std::to_string(d));
    h.update(std::span<const float>(values_.get() + i.offset, i.size));
  }
  return h.digest();
}

}  // namespace mimic::nn
