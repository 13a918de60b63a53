module;
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>
export module mimic.nn:params;

export namespace mimic::nn {

/// Handle of one named parameter inside a ParamSet (an index; stable for the set's lifetime).
struct ParamId {
  std::uint32_t index = 0;
};

/// Name, shape and place of one parameter in the slab.
struct ParamInfo {
  std::string name;        // PyTorch state_dict key, e.g. "trunk.0.weight"
  std::vector<int> shape;  // e.g. {out, in} for a Linear weight
  std::size_t offset = 0;  // first element in the slab (a multiple of kParamAlign)
  std::size_t size = 0;    // product of shape
};

/// Every parameter offset is a multiple of this many floats (64 bytes), so kernels may use
/// aligned vector loads; the gaps between parameters hold zeros in both slabs and stay zero
/// under every optimiser in mimic.optim (zero gradient, zero value).
inline constexpr std::size_t kParamAlign = 16;

/// All parameters of a model in one contiguous float32 slab plus one gradient slab of the same
/// layout, with named views. Parameters are added during setup (which may allocate); after that
/// views are stable and nothing allocates. Optimisers and EMA are single loops over values().
/// The slabs grow geometrically (or once, after reserve()), so building an n-float model copies
/// O(n) floats in total, not O(n · count).
class ParamSet {
 public:
  ParamSet() = default;
  /// Deep copy (both slabs).
  ParamSet(const ParamSet& other);
  /// Deep copy (both slabs).
  ParamSet& operator=(const ParamSet& other);
  /// Moves the slabs; views of `other` stay valid and now belong to this set; `other` becomes empty.
  ParamSet(ParamSet&& other) noexcept;
  /// Moves the slabs; `other` becomes empty.
  ParamSet& operator=(ParamSet&& other) noexcept;
  ~ParamSet() = default;

  /// Adds a zero-initialised parameter; the name must be new and every dimension positive.
  /// Invalidates spans taken earlier when the slab has to grow (see capacity()); ParamIds and
  /// offsets stay valid.
  ParamId add(std::string_view name, std::span<const int> shape);
  /// Convenience overload: add("trunk.0.weight", {out, in}).
  ParamId add(std::string_view name, std::initializer_list<int> shape);

  /// Makes room for `floats` slab entries (alignment gaps included), so adds up to that size never
  /// move the slabs; never shrinks.
  void reserve(std::size_t floats);
  /// Floats the slabs can hold before the next add moves them (>= slab_size()).
  [[nodiscard]] std::size_t capacity() const { return capacity_; }

  /// Number of parameters (entries).
  [[nodiscard]] std::size_t count() const { return infos_.size(); }
  /// Slab length in floats, including alignment gaps.
  [[nodiscard]] std::size_t slab_size() const { return size_; }
  /// Sum of all parameter sizes (no gaps): the number PyTorch reports.
  [[nodiscard]] std::size_t num_elements() const;
  /// Name, shape and offset of a parameter.
  [[nodiscard]] const ParamInfo& info(ParamId id) const;
  /// All entries in insertion order (the state_dict order).
  [[nodiscard]] std::span<const ParamInfo> infos() const { return infos_; }
  /// Looks a parameter up by name.
  [[nodiscard]] std::optional<ParamId> find(std::string_view name) const;

  /// The whole value slab (slab_size() floats, 64-byte aligned).
  [[nodiscard]] std::span<float> values() { return {values_.get(), size_}; }
  /// The whole value slab, read-only.
  [[nodiscard]] std::span<const float> values() const { return {values_.get(), size_}; }
  /// The whole gradient slab.
  [[nodiscard]] std::span<float> grads() { return {grads_.get(), size_}; }
  /// The whole gradient slab, read-only.
  [[nodiscard]] std::span<const float> grads() const { return {grads_.get(), size_}; }
  /// One parameter's values (row-major in its shape).
  [[nodiscard]] std::span<float> values(ParamId id);
  /// One parameter's values, read-only.
  [[nodiscard]] std::span<const float> values(ParamId id) const;
  /// One parameter's gradient.
  [[nodiscard]] std::span<float> grads(ParamId id);
  /// One parameter's gradient, read-only.
  [[nodiscard]] std::span<const float> grads(ParamId id) const;

  /// Sets every gradient to zero (kernels accumulate with +=).
  void zero_grad();
  /// Copies the values of `other`, which must have the same names and shapes.
  void copy_values_from(const ParamSet& other);
  /// True when every value is finite.
  [[nodiscard]] bool all_finite() const;
  /// core::Hasher digest of names, shapes and the bit patterns of all values.
  [[nodiscard]] std::uint64_t hash() const;

 private:
  struct AlignedDelete {
    void operator()(float* p) const;
  };
  using Slab = std::unique_ptr<float[], AlignedDelete>;
  static Slab allocate(std::size_t n);

  std::vector<ParamInfo> infos_;
  Slab values_;
  Slab grads_;
  std::size_t size_ = 0;      // floats in use (the views' extent)
  std::size_t capacity_ = 0;  // floats allocated in each slab; [size_, capacity_) holds zeros
};

}  // namespace mimic::nn
