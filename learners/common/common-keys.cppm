module;
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
export module mimic.learners.common:keys;
import mimic.core;
import :config;

export namespace mimic::learners {

/// The learning algorithms `mimic train --algo` accepts.
inline constexpr std::string_view kAlgos[] = {"bc", "dagger", "reinforce"};
/// The policy classes `mimic train --policy` accepts.
inline constexpr std::string_view kPolicies[] = {"mlp", "gaussian", "autoregressive"};

/// A default override: key name and its value in `--set` text form.
using KeyDefault = std::pair<std::string, std::string>;

/// Every config key `algo` reads, with mimic's generic defaults (the 579 Reacher values where the
/// handouts have one). Names mirror the handouts' variables (num_epochs, batch_size, lr, ...).
/// `algo` must be one of kAlgos (misuse aborts).
std::vector<ConfigKey> algo_keys(std::string_view algo);

/// algo_keys(algo) with the given defaults replaced (an alias's table); an override naming an
/// undeclared key is a misuse and aborts.
std::vector<ConfigKey> algo_keys(std::string_view algo, const std::vector<KeyDefault>& overrides);

/// A Config for `algo` holding `overrides` as its defaults; owner "algo <name>".
Config make_algo_config(std::string_view algo, const std::vector<KeyDefault>& overrides = {});

/// Checks the resolved values of `config` for consistency (positive sizes, known enum texts);
/// the error names the key and the accepted values.
core::Expected<void> validate_config(const Config& config);

/// True when `name` is in the list.
bool is_one_of(std::string_view name, std::span<const std::string_view> names);

/// "a, b, c" from a list of names.
std::string join_names(std::span<const std::string_view> names);

}  // namespace mimic::learners
