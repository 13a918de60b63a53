module;
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
export module mimic.learners.cli:json;

export namespace mimic::learners::cli {

/// A double as JSON with 17 significant digits ("%.17g"), so every value round-trips bit for bit;
/// NaN and Inf become null (JSON has no token for them).
std::string json_number(double value);

/// A JSON string literal with the required escapes.
std::string json_string(std::string_view text);

/// One JSON object on one line, fields in insertion order (the serve protocol's reply format).
class JsonLine {
 public:
  /// Adds "key": true|false.
  JsonLine& field_bool(std::string_view key, bool value);
  /// Adds "key": integer.
  JsonLine& field_int(std::string_view key, std::int64_t value);
  /// Adds "key": number (17 significant digits).
  JsonLine& field_number(std::string_view key, double value);
  /// Adds "key": "text".
  JsonLine& field_string(std::string_view key, std::string_view value);
  /// Adds "key": [numbers].
  JsonLine& field_array(std::string_view key, std::span<const double> values);
  /// Adds "key": <json>, where `json` is already-encoded JSON (a nested object).
  JsonLine& field_raw(std::string_view key, std::string_view json);
  /// The object text, "{...}" (no newline).
  [[nodiscard]] std::string str() const { return text_ + "}"; }

 private:
  void key(std::string_view name);
  std::string text_ = "{";
};

}  // namespace mimic::learners::cli
