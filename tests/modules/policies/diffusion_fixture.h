// The small diffusion spec (2-step history, chunks of 8 executed 4 at a time, a two-level 8/16 U-Net)
// the policy, actor and learner tests build on; include it after the std headers, before the imports.
#pragma once
#include <vector>
import mimic.policies;

namespace diffusion_fixture {

inline mimic::policies::DiffusionSpec tiny_spec(int obs_dim = 3, int act_dim = 2) {
  mimic::policies::DiffusionSpec s;
  s.obs_dim = obs_dim;
  s.act_dim = act_dim;
  s.obs_horizon = 2;
  s.pred_horizon = 8;
  s.action_horizon = 4;
  s.embed_dim = 8;
  s.down_dims = {8, 16};
  s.groups = 4;
  return s;
}

}  // namespace diffusion_fixture
