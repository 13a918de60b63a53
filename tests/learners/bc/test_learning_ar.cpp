// Learning results of issue 4 §5 for the autoregressive policy: on two-route pointmaze-course
// demonstrations (left or right corridor, p = 0.5 per episode) the autoregressive BC policy reaches
// >= 0.85 using both routes, while Gaussian BC on the same data stays visibly lower (it averages
// the two modes into the central wall).
#include <nlohmann/json.hpp>

#include <fstream>
#include <map>
#include <string>

#include "../common/run_mimic.h"

namespace {

// Route counts of the successful episodes from runs/<tag>-<seed>/eval.json (success_routes).
std::map<std::string, int> success_routes(const std::string& tag, int seed) {
  std::ifstream in(std::string(MIMIC_BINARY_DIR) + "/learning-runs/" + tag + "-" + std::to_string(seed) + "/eval.json");
  std::map<std::string, int> out;
  if (!in) return out;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("success_routes")) return out;
  for (const auto& [route, n] : j["success_routes"].items()) out[route] = n.get<int>();
  return out;
}

// The comparison's budget, the same for both policies: 1000 two-route demonstrations, 20 epochs
// (the course alias's 200 x 10 under-trains both; see the closing note of issue 4).
const std::string kTwoRoute = " --set expert_mode=two-route --set expert_episodes=1000 --set num_epochs=20";

}  // namespace

TEST(LearningAr, TwoRouteAutoregressiveUsesBothRoutesAndBeatsGaussian) {
  const auto ar = learning::mean_over_seeds(
      "main --env pointmaze --train behavior_cloning --policy autoregressive" + kTwoRoute, "ar-two-route");
  int left = 0, right = 0;
  for (int seed : {0, 1, 2}) {
    auto r = success_routes("ar-two-route", seed);
    std::printf("seed %d: left %d, right %d\n", seed, r["left"], r["right"]);
    left += r["left"];
    right += r["right"];
  }
  const auto gauss = learning::mean_over_seeds(
      "main --env pointmaze --train behavior_cloning --policy gaussian" + kTwoRoute, "gaussian-two-route");
  EXPECT_GE(ar.first, 0.85);
  ASSERT_GT(left + right, 0);
  EXPECT_GE(left, 0.25 * (left + right));
  EXPECT_GE(right, 0.25 * (left + right));
  EXPECT_LE(gauss.first, ar.first - 0.3);
}
