module;
#include <span>
#include <vector>
module mimic.learners.common;
import mimic.core;

namespace mimic::learners {

void Transitions::append(const Path& path) {
  const auto& acts = path.labels.empty() ? path.actions : path.labels;
  core::check(path.obs.size() == static_cast<std::size_t>(path.length) * obs_dim &&
                  acts.size() == static_cast<std::size_t>(path.length) * act_dim,
              "Transitions::append: path sizes do not match obs_dim/act_dim");
  append_rows(path.obs, acts);
}

void Transitions::append_rows(std::span<const double> obs_rows, std::span<const double> action_rows) {
  core::check(obs_dim > 0 && act_dim > 0, "Transitions: set obs_dim and act_dim first");
  core::check(obs_rows.size() % obs_dim == 0 && action_rows.size() % act_dim == 0 &&
                  obs_rows.size() / obs_dim == action_rows.size() / act_dim,
              "Transitions::append_rows: obs and actions must have the same number of rows");
  // The references stack float64 observations and cast to float32 (torch .float()).
  for (double v : obs_rows) obs.push_back(static_cast<float>(v));
  for (double v : action_rows) actions.push_back(static_cast<float>(v));
}

Transitions stack_paths(std::span<const Path> paths, int obs_dim, int act_dim) {
  Transitions t;
  t.obs_dim = obs_dim;
  t.act_dim = act_dim;
  for (const auto& p : paths) t.append(p);
  return t;
}

}  // namespace mimic::learners
