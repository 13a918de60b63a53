module;
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>
// Internal partition: the table row type and one adder per env module. An adder is compiled
// only when its env module is part of the build (see CMakeLists.txt), so a name is never
// registered without a real implementation behind it.
module mimic.envs.registry:entries;
import :types;
import mimic.core;
import mimic.envs.api;

namespace mimic::envs::registry {

/// One registry row.
struct Entry {
  EnvInfo info;
  std::function<core::Expected<std::unique_ptr<Env>>(const EnvOptions&)> make_env;
  // Builds the expert for `mode` (already validated against info.expert_modes) with Gaussian
  // action noise `noise_sigma` (validated >= 0). An env module whose experts have their own
  // documented noise option uses it; otherwise the adder wraps with add_action_noise.
  std::function<core::Expected<std::unique_ptr<Expert>>(std::string_view mode, const EnvOptions&, double noise_sigma)>
      make_expert;
};

/// Splits "key=value" options, rejecting keys not in `allowed` (error names the env and the valid keys).
core::Expected<std::vector<std::pair<std::string, std::string>>> parse_params(const EnvInfo& info,
                                                                              const std::vector<std::string>& params);

/// "1"/"true"/"0"/"false" -> bool; the error names the option and the env.
core::Expected<bool> param_bool(const EnvInfo& info, const std::string& key, const std::string& value);
/// A finite decimal number; the error names the option and the env.
core::Expected<double> param_double(const EnvInfo& info, const std::string& key, const std::string& value);

void add_reacher_entries(std::vector<Entry>& table);
void add_inverted_pendulum_entries(std::vector<Entry>& table);
void add_point_maze_entries(std::vector<Entry>& table);

}  // namespace mimic::envs::registry
