module;
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
export module mimic.envs.registry:plugin;
import :types;
import mimic.core;
import mimic.envs.api;

// How an environment plugs in. An env is one folder, envs/<env>/, holding
//   - the module mimic.envs.<env> (the Env, its experts; mimic_module in its CMakeLists.txt), and
//   - a registration unit, <env>-register.cpp, named by REGISTER in that mimic_module call: an
//     ordinary source file (every #include before the first import) that imports this module and
//     the env's own, builds one Entry per registry name and hands them to add_envs from a
//     namespace-scope constant:
//         [[maybe_unused]] const bool kRegistered = mimic::envs::registry::add_envs(
//             "mimic.envs.<env>", <order>, {entry_a(), entry_b()});
// plus its tests, tests/envs/<env>/. Nothing else is edited: the top-level build finds the folder,
// REGISTER compiles the unit into mimic.envs.all (object files, so the linker cannot drop the
// self-registering constant), and the `mimic` binary and every test that lists
// mimic.envs.registry link mimic.envs.all, so `mimic envs`, make_env and the renderer see the new
// names. The registration unit is also where option parsing (parse_params, param_bool,
// param_double) and the env's hooks in EnvInfo live; a learner never imports the env's module.
export namespace mimic::envs::registry {

/// One registry row: what a name is (EnvInfo) and how to build its env and its expert.
struct Entry {
  EnvInfo info;
  /// Builds the env from its options (params already split by the caller's parse_params).
  std::function<core::Expected<std::unique_ptr<Env>>(const EnvOptions&)> make_env;
  /// Builds the expert for `mode` (already validated against info.expert_modes) with Gaussian
  /// action noise `noise_sigma` (validated >= 0). An env whose experts have their own documented
  /// noise option uses it; otherwise wrap with add_action_noise. Empty = no expert.
  std::function<core::Expected<std::unique_ptr<Expert>>(std::string_view mode, const EnvOptions&, double noise_sigma)>
      make_expert;
};

/// Adds the registry names of module `module` (e.g. "mimic.envs.reacher"), listed in the given
/// order after the names of modules with a lower `order` (ties: by module name), so listings do
/// not depend on the order in which static initialisers run. Returns true, to initialise a
/// namespace-scope constant. Call during static initialisation only (the table is not locked);
/// a name registered twice aborts naming both modules.
bool add_envs(std::string_view module, int order, std::vector<Entry> entries);

/// The modules that added names, in listing order (tests check that every env folder of the
/// build reached the binary).
std::vector<std::string> registered_modules();

/// Splits "key=value" options, rejecting keys not in `info.params` (the error names the env and
/// the valid keys).
core::Expected<std::vector<std::pair<std::string, std::string>>> parse_params(const EnvInfo& info,
                                                                              const std::vector<std::string>& params);
/// "1"/"true"/"0"/"false" -> bool; the error names the option and the env.
core::Expected<bool> param_bool(const EnvInfo& info, const std::string& key, const std::string& value);
/// A finite decimal number; the error names the option and the env.
core::Expected<double> param_double(const EnvInfo& info, const std::string& key, const std::string& value);

}  // namespace mimic::envs::registry
