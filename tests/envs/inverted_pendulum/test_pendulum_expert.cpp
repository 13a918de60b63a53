#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <span>
#include <vector>

import mimic.core;
import mimic.envs.api;
import mimic.envs.inverted_pendulum;

namespace ip = mimic::envs::inverted_pendulum;

namespace {

double balance_rate(const ip::LqrOptions& options, int episodes, std::uint64_t seed, double* max_x = nullptr) {
  auto env = ip::make_inverted_pendulum(1000, ip::Version::v5);
  ip::Lqr lqr(options);
  auto d = env->make_data(episodes);
  env->reset(d, seed);
  lqr.prepare(episodes, seed);
  std::vector<double> actions(episodes);
  std::vector<int> alive(episodes, 1);
  double worst_x = 0.0;
  for (int t = 0; t < 1000; ++t) {
    for (int i = 0; i < episodes; ++i) lqr.act(i, env->obs(d, i), std::span<double>(&actions[i], 1));
    env->step(d, actions);
    for (int i = 0; i < episodes; ++i) {
      if (d.terminated[i]) alive[i] = 0;
      if (alive[i]) worst_x = std::max(worst_x, std::abs(d.qpos[i * 2]));
    }
  }
  int survived = 0;
  for (int i = 0; i < episodes; ++i) {
    survived += alive[i];
    if (alive[i]) EXPECT_TRUE(d.success[i]);
  }
  if (max_x) *max_x = worst_x;
  return survived / static_cast<double>(episodes);
}

}  // namespace

TEST(PendulumExpert, EquilibriumAndGainAreSane) {
  ip::Lqr lqr;
  // tan(theta_eq) = -e_x / e_z = -0.0005 / 0.3 (the 1 mm pole offset).
  EXPECT_NEAR(lqr.equilibrium()[1], -std::atan(0.0005 / 0.3), 1e-9);
  for (const double k : lqr.gain()) EXPECT_TRUE(std::isfinite(k));
  EXPECT_LT(lqr.gain()[1], 0.0);  // tipping toward +x (theta > 0) is answered by pushing the cart to +x
}

TEST(PendulumExpert, LqrBalances1000StepsInSeededEpisodes) {
  double max_x = 0.0;
  const double rate = balance_rate({}, 1000, 2718, &max_x);
  std::printf("LQR: %.1f %% of 1000 episodes balance 1000 steps (max |x| %.4f m)\n", 100 * rate, max_x);
  EXPECT_GE(rate, 0.99);
}

TEST(PendulumExpert, NoisyLqrStillBalancesMostly) {
  ip::LqrOptions noisy;
  noisy.noise_std = 0.3;
  const double rate = balance_rate(noisy, 100, 11);
  std::printf("LQR with noise 0.3: %.1f %% balance 1000 steps\n", 100 * rate);
  EXPECT_GE(rate, 0.9);
}
