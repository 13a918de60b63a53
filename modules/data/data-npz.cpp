module;
#include <cstdint>
#include <initializer_list>
#include <string>
#include <vector>
module mimic.data;

import mimic.checkpoint;
import mimic.core;

namespace mimic::data {

namespace {

using checkpoint::DType;
using checkpoint::NamedTensor;
using checkpoint::shape_string;

core::Error bad(std::string what) { return core::make_error(core::ErrorCode::mismatch, std::move(what)); }

core::Expected<const NamedTensor*> float_array(const std::vector<NamedTensor>& arrays, const std::string& name,
                                               bool required) {
  const NamedTensor* t = checkpoint::find_tensor(arrays, name);
  if (t == nullptr) {
    if (required) return core::make_error(core::ErrorCode::not_found, "missing array '" + name + "'");
    return t;
  }
  if (t->dtype != DType::f32 && t->dtype != DType::f64)
    return bad("'" + name + "' is " + std::string(checkpoint::dtype_name(t->dtype)) + ", expected float32 or float64");
  return t;
}

const NamedTensor* first_of(const std::vector<NamedTensor>& arrays, std::initializer_list<const char*> names) {
  for (const char* n : names)
    if (const auto* t = checkpoint::find_tensor(arrays, n)) return t;
  return nullptr;
}

// Appends rows [from, to) of a row-major array with `width` values per row.
void copy_rows(const std::vector<double>& src, std::int64_t width, std::int64_t from, std::int64_t to,
               std::vector<double>& out) {
  out.insert(out.end(), src.begin() + from * width, src.begin() + to * width);
}

std::int64_t inner(const NamedTensor& t, std::size_t lead) {
  std::int64_t d = 1;
  for (std::size_t i = lead; i < t.shape.size(); ++i) d *= t.shape[i];
  return d;
}

core::Expected<Dataset> read_arrays(const std::vector<NamedTensor>& arrays) {
  auto obs_t = float_array(arrays, "observations", true);
  if (!obs_t) return obs_t.error();
  auto act_t = float_array(arrays, "actions", true);
  if (!act_t) return act_t.error();
  auto rew_t = float_array(arrays, "rewards", false);
  if (!rew_t) return rew_t.error();
  auto next_t = float_array(arrays, "next_observations", false);
  if (!next_t) return next_t.error();
  const NamedTensor& obs = **obs_t;
  const NamedTensor& act = **act_t;
  const NamedTensor* terms = first_of(arrays, {"terminations", "terminals"});
  const NamedTensor* truncs = first_of(arrays, {"truncations", "timeouts"});
  const bool per_episode = obs.shape.size() == 3;
  if (!per_episode && obs.shape.size() != 2)
    return bad("'observations' has shape " + shape_string(obs.shape) + ", expected (E x T x obs_dim) or (N x obs_dim)");

  // Episode layout: [start, end) step ranges over a flat row index, plus the obs rows per episode.
  std::vector<std::int64_t> starts, stops;
  std::int64_t obs_rows_per_step_episode = 0;  // T_o for the 3-d layout
  std::int64_t steps_total = 0;
  Dataset ds;
  ds.meta.source = "npz";
  if (per_episode) {
    const std::int64_t e = obs.shape[0], t_o = obs.shape[1];
    if (act.shape.size() < 2 || act.shape.size() > 3 || act.shape[0] != e)
      return bad("'actions' has shape " + shape_string(act.shape) + ", observations " + shape_string(obs.shape) +
                 " (expected E x T x act_dim with the same E)");
    const std::int64_t t = act.shape[1];
    if (t_o != t && t_o != t + 1)
      return bad("'observations' has " + std::to_string(t_o) + " rows per episode, 'actions' " + std::to_string(t) +
                 " (expected T or T + 1 observations)");
    for (std::int64_t k = 0; k < e; ++k) starts.push_back(k * t), stops.push_back((k + 1) * t);
    obs_rows_per_step_episode = t_o;
    ds.final_observation = t_o == t + 1;
    ds.meta.obs_dim = inner(obs, 2);
    ds.meta.act_dim = inner(act, 2);
    steps_total = e * t;
  } else {
    const std::int64_t n = obs.shape[0];
    if (act.shape.empty() || act.shape.size() > 2 || act.shape[0] != n)
      return bad("'actions' has shape " + shape_string(act.shape) + ", observations " + shape_string(obs.shape) +
                 " (expected the same number of rows)");
    const NamedTensor* ends = checkpoint::find_tensor(arrays, "episode_ends");
    if (ends != nullptr) {
      if (ends->dtype != DType::i64 || ends->shape.size() != 1)
        return bad("'episode_ends' must be a 1-d integer array, found " +
                   std::string(checkpoint::dtype_name(ends->dtype)) + " " + shape_string(ends->shape));
      std::int64_t prev = 0;
      for (std::int64_t end : ends->i64()) {
        if (end <= prev || end > n)
          return bad("'episode_ends' is not increasing within 1.." + std::to_string(n) + " (found " +
                     std::to_string(end) + ")");
        starts.push_back(prev), stops.push_back(end), prev = end;
      }
      if (prev != n)
        return bad("'episode_ends' ends at " + std::to_string(prev) + ", the arrays have " + std::to_string(n) +
                   " rows");
    } else if (const NamedTensor* flags = first_of(arrays, {"dones", "terminals", "terminations"})) {
      if (flags->numel() != n)
        return bad("'" + flags->name + "' has " + std::to_string(flags->numel()) + " values, expected " +
                   std::to_string(n));
      const auto v = flags->to_f64();
      std::int64_t prev = 0;
      for (std::int64_t i = 0; i < n; ++i)
        if (v[static_cast<std::size_t>(i)] != 0 || i == n - 1)
          starts.push_back(prev), stops.push_back(i + 1), prev = i + 1;
    } else if (n > 0) {
      starts.push_back(0), stops.push_back(n);
    }
    ds.final_observation = false;
    ds.meta.obs_dim = inner(obs, 1);
    ds.meta.act_dim = inner(act, 1);
    steps_total = n;
  }
  if (rew_t && *rew_t != nullptr && (**rew_t).numel() != steps_total)
    return bad("'rewards' has shape " + shape_string((**rew_t).shape) + ", expected " + std::to_string(steps_total) +
               " values");
  const NamedTensor* next = *next_t;
  if (next != nullptr && (ds.final_observation || next->shape != obs.shape))
    return bad("'next_observations' has shape " + shape_string(next->shape) + ", expected per-step observations " +
               shape_string(obs.shape));
  for (const NamedTensor* f : {terms, truncs})
    if (f != nullptr && f->numel() != steps_total)
      return bad("'" + f->name + "' has " + std::to_string(f->numel()) + " values, expected " +
                 std::to_string(steps_total));
  ds.meta.obs_dtype = obs.dtype == DType::f32 ? Scalar::f32 : Scalar::f64;
  ds.meta.action_dtype = act.dtype == DType::f32 ? Scalar::f32 : Scalar::f64;
  const auto obs_v = obs.to_f64(), act_v = act.to_f64();
  const auto rew_v =
      *rew_t != nullptr ? (**rew_t).to_f64() : std::vector<double>(static_cast<std::size_t>(steps_total), 0.0);
  const auto next_v = next != nullptr ? next->to_f64() : std::vector<double>{};
  const auto term_v = terms != nullptr ? terms->to_f64() : std::vector<double>{};
  const auto trunc_v = truncs != nullptr ? truncs->to_f64() : std::vector<double>{};
  const std::int64_t od = ds.meta.obs_dim, ad = ds.meta.act_dim;
  for (std::size_t k = 0; k < starts.size(); ++k) {
    const std::int64_t a = starts[k], b = stops[k];
    Episode e;
    e.id = static_cast<std::int64_t>(k);
    // First observation row of this episode in the observation array.
    const std::int64_t o0 = per_episode ? static_cast<std::int64_t>(k) * obs_rows_per_step_episode : a;
    copy_rows(obs_v, od, o0, o0 + (per_episode ? obs_rows_per_step_episode : b - a), e.observations);
    // Per-step data: the last next_observation is the episode's final observation.
    if (next != nullptr) copy_rows(next_v, od, o0 + (b - a) - 1, o0 + (b - a), e.observations);
    copy_rows(act_v, ad, a, b, e.actions);
    copy_rows(rew_v, 1, a, b, e.rewards);
    for (std::int64_t i = a; i < b; ++i) {
      e.terminations.push_back(term_v.empty() ? 0 : term_v[static_cast<std::size_t>(i)] != 0);
      e.truncations.push_back(trunc_v.empty()
                                  ? (i == b - 1 && (term_v.empty() || term_v[static_cast<std::size_t>(i)] == 0))
                                  : trunc_v[static_cast<std::size_t>(i)] != 0);
    }
    ds.episodes.push_back(std::move(e));
  }
  if (next != nullptr) ds.final_observation = true;
  if (auto ok = validate(ds); !ok) return ok.error();
  return ds;
}

}  // namespace

core::Expected<Dataset> read_npz_dataset(const std::string& path) {
  auto arrays = checkpoint::read_npz(path);
  if (!arrays) {
    core::Error e = arrays.error();  // "<path>: cause" becomes "dataset <path>: cause"
    if (!e.context.empty() && e.context.front() == path) e.context.erase(e.context.begin());
    return e.with_context("dataset " + path);
  }
  auto ds = read_arrays(*arrays);
  if (!ds) return ds.error().with_context("dataset " + path);
  return ds;
}

}  // namespace mimic::data
