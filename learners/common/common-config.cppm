module;
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>
export module mimic.learners.common:config;
import mimic.core;

export namespace mimic::learners {

/// The type of a config value; values are parsed and range-checked when set.
enum class ConfigType { integer, real, boolean, text };

/// One declared config key: its name (mirroring the handouts' variables), type, default, help.
struct ConfigKey {
  std::string name;
  ConfigType type = ConfigType::integer;
  std::string default_value;  // in the same text form `--set key=value` takes
  std::string help;
};

/// A typed key-value configuration with a fixed set of declared keys. Unknown keys and
/// unparsable values are errors that name the key and list the valid ones.
class Config {
 public:
  /// A configuration holding every key at its default. `owner` names it in errors ("algo bc").
  Config(std::string owner, std::vector<ConfigKey> keys);

  /// Sets `key` from text; errors name the key and the valid keys or the expected type.
  core::Expected<void> set(std::string_view key, std::string_view value);
  /// Applies one "key=value" assignment (the CLI's --set).
  core::Expected<void> assign(std::string_view assignment);
  /// Applies every member of a JSON object file (the CLI's --config); the path is in errors.
  core::Expected<void> merge_json_file(const std::string& path);

  /// Integer value of a declared key (misuse of an undeclared key or wrong type aborts).
  [[nodiscard]] std::int64_t integer(std::string_view key) const;
  /// Real value of a declared key.
  [[nodiscard]] double real(std::string_view key) const;
  /// Boolean value of a declared key.
  [[nodiscard]] bool boolean(std::string_view key) const;
  /// Text value of a declared key.
  [[nodiscard]] const std::string& text(std::string_view key) const;
  /// True when the key is declared.
  [[nodiscard]] bool has(std::string_view key) const;

  /// The resolved configuration as a JSON object (typed values, keys in declaration order).
  [[nodiscard]] std::string to_json() const;
  /// One line per key: name, type, default and help (the CLI's --help-config).
  [[nodiscard]] std::string describe() const;
  /// The declared key names, comma-separated, in declaration order.
  [[nodiscard]] std::string key_list() const;

 private:
  [[nodiscard]] std::size_t index_of(std::string_view key) const;
  std::string owner_;
  std::vector<ConfigKey> keys_;
  std::vector<std::string> values_;  // (keys_.size()) canonical text of each value
};

}  // namespace mimic::learners
