module;
#include <string>
#include <utility>
#include <variant>
#include <vector>
export module mimic.core:error;

export namespace mimic::core {

/// What went wrong, by cause; the CLI maps every code to exit status 2.
enum class ErrorCode {
  invalid_argument,  ///< a bad flag, config key or value
  not_found,         ///< a missing file, key or name
  io,                ///< a read or write failed
  corrupt,           ///< a file failed its checksum or is truncated
  version,           ///< a file format version this build does not read
  mismatch,          ///< sizes or architectures that do not fit together
  numeric,           ///< NaN or Inf where a finite value is required
  unsupported,       ///< a valid request this build cannot serve
};

/// Short lower-case name of an error code ("not_found").
std::string_view error_code_name(ErrorCode code);

/// A recoverable error: a cause, a message, and the context it passed through (outermost first).
struct Error {
  ErrorCode code = ErrorCode::invalid_argument;
  std::string message;               // what is wrong, one line
  std::vector<std::string> context;  // outermost first: "checkpoint runs/x/best.ckpt", ...

  /// Returns a copy with `where` prepended to the context chain.
  [[nodiscard]] Error with_context(std::string where) const;
  /// One line: "context: context: message".
  [[nodiscard]] std::string describe() const;
};

/// Builds an Error from a code and a message.
Error make_error(ErrorCode code, std::string message);

/// A value or an Error. Accessing the wrong alternative is a misuse and aborts with a message.
template <class T>
class [[nodiscard]] Expected {
 public:
  /// Holds a value.
  Expected(T value) : state_(std::in_place_index<0>, std::move(value)) {}
  /// Holds an error.
  Expected(Error error) : state_(std::in_place_index<1>, std::move(error)) {}

  /// True when a value is held.
  [[nodiscard]] bool has_value() const { return state_.index() == 0; }
  /// True when a value is held.
  explicit operator bool() const { return has_value(); }
  /// The value; aborts if an error is held.
  T& value() & {
    require_value();
    return std::get<0>(state_);
  }
  /// The value; aborts if an error is held.
  const T& value() const& {
    require_value();
    return std::get<0>(state_);
  }
  /// The value, moved out; aborts if an error is held.
  T&& value() && {
    require_value();
    return std::move(std::get<0>(state_));
  }
  /// Dereferences to the value.
  T& operator*() & { return value(); }
  /// Dereferences to the value.
  const T& operator*() const& { return value(); }
  /// Member access on the value.
  T* operator->() { return &value(); }
  /// Member access on the value.
  const T* operator->() const { return &value(); }
  /// The error; aborts if a value is held.
  [[nodiscard]] const Error& error() const {
    if (has_value()) abort_wrong_access(false);
    return std::get<1>(state_);
  }

 private:
  void require_value() const {
    if (!has_value()) abort_wrong_access(true, &std::get<1>(state_));
  }
  [[noreturn]] static void abort_wrong_access(bool wanted_value, const Error* held = nullptr);
  std::variant<T, Error> state_;
};

/// Success or an Error.
template <>
class [[nodiscard]] Expected<void> {
 public:
  /// Success.
  Expected() = default;
  /// Holds an error.
  Expected(Error error) : error_(std::move(error)), failed_(true) {}
  /// True on success.
  [[nodiscard]] bool has_value() const { return !failed_; }
  /// True on success.
  explicit operator bool() const { return !failed_; }
  /// The error; only meaningful when has_value() is false.
  [[nodiscard]] const Error& error() const { return error_; }

 private:
  Error error_;
  bool failed_ = false;
};

/// Shared abort path for Expected misuse (prints what was held).
[[noreturn]] void abort_expected_access(bool wanted_value, const Error* held);

template <class T>
void Expected<T>::abort_wrong_access(bool wanted_value, const Error* held) {
  abort_expected_access(wanted_value, held);
}

}  // namespace mimic::core
