module;
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <span>
#include <vector>
module mimic.learners.diffusion;
import mimic.core;

namespace mimic::learners::diffusion {

namespace {

// Window start range [first, last] for an episode of length L.
void start_range(int length, Windowing rule, int to, int tp, int ta, int& first, int& last) {
  if (rule == Windowing::course) {
    // pad_before = T_o − 1, pad_after = T_a − 1: idx = −pad_before … L − T_p + pad_after.
    first = -(to - 1);
    last = length - tp + (ta - 1);
  } else {
    // range(−pad_before, L − T_p + pad_after) with pad_after = T_p − T_o (exclusive end).
    first = -(to - 1);
    last = length - tp + (tp - to) - 1;
  }
}

}  // namespace

std::int64_t window_count(int length, Windowing rule, int obs_horizon, int pred_horizon, int action_horizon) {
  int first = 0, last = 0;
  start_range(length, rule, obs_horizon, pred_horizon, action_horizon, first, last);
  return std::max(0, last - first + 1);
}

ChunkData make_windows(std::span<const Demo> demos, Windowing rule, int obs_dim, int act_dim, int obs_horizon,
                       int pred_horizon, int action_horizon, std::span<const float> pad_action) {
  core::check(obs_dim > 0 && act_dim > 0 && obs_horizon >= 1 && pred_horizon >= obs_horizon, "make_windows: bad sizes");
  core::check(pad_action.empty() || pad_action.size() == static_cast<std::size_t>(act_dim),
              "make_windows: pad_action must have act_dim entries");
  ChunkData out;
  out.obs_dim = obs_dim;
  out.act_dim = act_dim;
  out.obs_horizon = obs_horizon;
  out.pred_horizon = pred_horizon;
  std::int64_t total = 0;
  for (const auto& d : demos) total += window_count(d.length, rule, obs_horizon, pred_horizon, action_horizon);
  out.n = total;
  out.obs.resize(static_cast<std::size_t>(total) * obs_horizon * obs_dim);
  out.actions.resize(static_cast<std::size_t>(total) * pred_horizon * act_dim);
  const std::size_t od = static_cast<std::size_t>(obs_dim), ad = static_cast<std::size_t>(act_dim);
  std::size_t w = 0;
  for (const auto& d : demos) {
    const int L = d.length;
    core::check(L >= 1 && d.actions.size() == L * ad && d.obs.size() >= L * od,
                "make_windows: an episode's obs/actions do not match its length");
    int first = 0, last = 0;
    start_range(L, rule, obs_horizon, pred_horizon, action_horizon, first, last);
    for (int s = first; s <= last; ++s, ++w) {
      float* ob = out.obs.data() + w * obs_horizon * od;
      float* ac = out.actions.data() + w * pred_horizon * ad;
      // Both rules clamp the observation index into the episode: the course repeats the first
      // (and, past the end, the last) buffer row; MS-DP prepends obs[0]. Within the first T_o
      // rows the two agree, since s + T_o − 1 ≤ L − 1 for every MS-DP start.
      for (int k = 0; k < obs_horizon; ++k) {
        const int src = std::clamp(s + k, 0, L - 1);
        std::memcpy(ob + k * od, d.obs.data() + src * od, od * sizeof(float));
      }
      for (int k = 0; k < pred_horizon; ++k) {
        const int src = s + k;
        float* dst = ac + k * ad;
        if (src < 0) {
          std::memcpy(dst, d.actions.data(), ad * sizeof(float));
        } else if (src < L) {
          std::memcpy(dst, d.actions.data() + src * ad, ad * sizeof(float));
        } else if (rule == Windowing::course) {
          std::memcpy(dst, d.actions.data() + (L - 1) * ad, ad * sizeof(float));  // edge repetition
        } else if (!pad_action.empty()) {
          std::memcpy(dst, pad_action.data(), ad * sizeof(float));
        } else {
          std::fill(dst, dst + ad, 0.0f);
        }
      }
    }
  }
  return out;
}

}  // namespace mimic::learners::diffusion
