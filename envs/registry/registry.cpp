module;
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>
module mimic.envs.registry;
import mimic.core;
import mimic.envs.api;

namespace mimic::envs::registry {
namespace {

// One add_envs call: a module's names in its own order.
struct Group {
  std::string module;
  int order = 0;
  std::vector<Entry> entries;
};

// Construct on first use: registration units run during static initialisation, in an order the
// linker chooses, possibly before this unit's own initialisers.
std::vector<Group>& groups() {
  static std::vector<Group> g;
  return g;
}

std::string joined(const std::vector<std::string>& items) {
  std::string out;
  for (std::size_t k = 0; k < items.size(); ++k) out += (k ? ", " : "") + items[k];
  return out;
}

const Entry* find_entry(std::string_view name) {
  for (const Group& group : groups()) {
    for (const Entry& e : group.entries) {
      if (e.info.name == name) return &e;
    }
  }
  return nullptr;
}

core::Expected<const Entry*> find(std::string_view name) {
  if (const Entry* e = find_entry(name)) return e;
  const std::vector<std::string> names = env_names();
  return core::make_error(
      core::ErrorCode::invalid_argument,
      "unknown env '" + std::string(name) +
          "'; valid: " + (names.empty() ? std::string("(none: no environment module is built yet)") : joined(names)));
}

// Per-env Gaussian noise from streams derived from the expert's seed, so noisy demonstrations
// are reproducible and env i's noise does not depend on how many envs run beside it.
class NoisyExpert final : public Expert {
 public:
  NoisyExpert(std::unique_ptr<Expert> inner, const EnvSpec& spec, double sigma)
      : inner_(std::move(inner)), low_(spec.act_low), high_(spec.act_high), sigma_(sigma) {}
  void prepare(int n_envs, std::uint64_t seed) override {
    inner_->prepare(n_envs, seed);
    const core::Rng root(core::mix64(seed, kNoiseStream));
    rng_.clear();
    for (int i = 0; i < n_envs; ++i) rng_.push_back(root.split(static_cast<std::uint64_t>(i)));
  }
  void begin_episode(int i, std::span<const double> obs) override { inner_->begin_episode(i, obs); }
  void act(int i, std::span<const double> obs, std::span<double> action) override {
    inner_->act(i, obs, action);
    core::check(i >= 0 && static_cast<std::size_t>(i) < rng_.size(), "NoisyExpert::act: prepare() first");
    for (std::size_t j = 0; j < action.size(); ++j) {
      action[j] = std::clamp(action[j] + sigma_ * rng_[i].normal(), low_[j], high_[j]);
    }
  }

 private:
  static constexpr std::uint64_t kNoiseStream = 0x6e6f697365ull;  // "noise"
  std::unique_ptr<Expert> inner_;
  std::vector<double> low_, high_;  // (act_dim)
  double sigma_;
  std::vector<core::Rng> rng_;  // (n_envs)
};

}  // namespace

bool add_envs(std::string_view module, int order, std::vector<Entry> entries) {
  std::vector<Group>& g = groups();
  for (const Entry& e : entries) {
    for (const Group& other : g) {
      for (const Entry& o : other.entries) {
        if (o.info.name == e.info.name) {
          core::fail("add_envs: env '" + e.info.name + "' is registered by both " + other.module + " and " +
                     std::string(module));
        }
      }
    }
  }
  Group group{std::string(module), order, std::move(entries)};
  const auto at = std::find_if(g.begin(), g.end(), [&](const Group& other) {
    return other.order > group.order || (other.order == group.order && other.module > group.module);
  });
  g.insert(at, std::move(group));
  return true;
}

std::vector<std::string> registered_modules() {
  std::vector<std::string> out;
  for (const Group& group : groups()) out.push_back(group.module);
  return out;
}

core::Expected<std::vector<std::pair<std::string, std::string>>> parse_params(const EnvInfo& info,
                                                                              const std::vector<std::string>& params) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string& p : params) {
    const auto eq = p.find('=');
    const std::string key = p.substr(0, eq);
    bool known = false;
    for (const std::string& allowed : info.params) known = known || allowed.substr(0, allowed.find('=')) == key;
    if (eq == std::string::npos || !known) {
      return core::make_error(core::ErrorCode::invalid_argument,
                              "unknown option '" + p + "' for env " + info.name +
                                  "; valid: " + (info.params.empty() ? std::string("(none)") : joined(info.params)));
    }
    out.emplace_back(key, p.substr(eq + 1));
  }
  return out;
}

core::Expected<bool> param_bool(const EnvInfo& info, const std::string& key, const std::string& value) {
  if (value == "1" || value == "true") return true;
  if (value == "0" || value == "false") return false;
  return core::make_error(core::ErrorCode::invalid_argument,
                          "option " + key + "=" + value + " for env " + info.name + ": expected 0, 1, true or false");
}

core::Expected<double> param_double(const EnvInfo& info, const std::string& key, const std::string& value) {
  char* end = nullptr;
  const double v = std::strtod(value.c_str(), &end);
  if (value.empty() || end != value.c_str() + value.size() || !std::isfinite(v)) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "option " + key + "=" + value + " for env " + info.name + ": expected a finite number");
  }
  return v;
}

std::vector<std::string> env_names() {
  std::vector<std::string> names;
  for (const Group& group : groups()) {
    for (const Entry& e : group.entries) names.push_back(e.info.name);
  }
  return names;
}

core::Expected<EnvInfo> env_info(std::string_view name) {
  auto entry = find(name);
  if (!entry) return entry.error();
  return (*entry)->info;
}

core::Expected<std::unique_ptr<Env>> make_env(std::string_view name, const EnvOptions& options) {
  auto entry = find(name);
  if (!entry) return entry.error();
  if (options.max_steps < 0) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "max_steps must be >= 0, got " + std::to_string(options.max_steps));
  }
  return (*entry)->make_env(options);
}

core::Expected<std::unique_ptr<Expert>> make_expert(std::string_view env_name, const ExpertOptions& options,
                                                    const EnvOptions& env_options) {
  auto entry = find(env_name);
  if (!entry) return entry.error();
  const EnvInfo& info = (*entry)->info;
  if (info.expert_modes.empty() || !(*entry)->make_expert) {
    return core::make_error(core::ErrorCode::unsupported, "env " + info.name + " has no scripted expert");
  }
  const std::string mode = options.mode.empty() ? info.expert_modes.front() : options.mode;
  bool known = false;
  for (const std::string& m : info.expert_modes) known = known || m == mode;
  if (!known) {
    return core::make_error(core::ErrorCode::invalid_argument, "unknown expert mode '" + mode + "' for env " +
                                                                   info.name + "; valid: " + joined(info.expert_modes));
  }
  if (!std::isfinite(options.noise_sigma) || options.noise_sigma < 0.0) {
    return core::make_error(core::ErrorCode::invalid_argument,
                            "expert noise sigma must be finite and >= 0, got " + std::to_string(options.noise_sigma));
  }
  return (*entry)->make_expert(mode, env_options, options.noise_sigma);
}

std::unique_ptr<Expert> add_action_noise(std::unique_ptr<Expert> inner, const EnvSpec& spec, double sigma) {
  core::check(inner != nullptr, "add_action_noise: no expert");
  if (sigma == 0.0) return inner;
  return std::make_unique<NoisyExpert>(std::move(inner), spec, sigma);
}

}  // namespace mimic::envs::registry
