module;
#include <array>
#include <cctype>
#include <optional>
#include <string>
#include <string_view>
#include <vector>
module mimic.envs.maniskill;

namespace mimic::envs::maniskill {
namespace {

constexpr std::array<std::string_view, 4> kModes{"pd_joint_delta_pos", "pd_joint_pos", "pd_ee_delta_pos",
                                                 "pd_ee_delta_pose"};
constexpr std::array<std::string_view, 3> kRewards{"normalized_dense", "dense", "sparse"};

bool same_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k)
    if (std::tolower(static_cast<unsigned char>(a[k])) != std::tolower(static_cast<unsigned char>(b[k]))) return false;
  return true;
}

}  // namespace

std::optional<Task> parse_task(std::string_view name) {
  for (Task t : {Task::push_cube, Task::pick_cube})
    if (same_ignoring_case(name, task_name(t)) || same_ignoring_case(name, task_id(t))) return t;
  return std::nullopt;
}

std::optional<ControlMode> parse_control_mode(std::string_view name) {
  for (std::size_t k = 0; k < kModes.size(); ++k)
    if (name == kModes[k]) return static_cast<ControlMode>(k);
  return std::nullopt;
}

std::optional<RewardMode> parse_reward_mode(std::string_view name) {
  for (std::size_t k = 0; k < kRewards.size(); ++k)
    if (name == kRewards[k]) return static_cast<RewardMode>(k);
  return std::nullopt;
}

std::optional<IkSolver> parse_ik_solver(std::string_view name) {
  if (name == "clik") return IkSolver::clik;
  if (name == "lm") return IkSolver::lm;
  return std::nullopt;
}

std::string_view task_id(Task task) { return task == Task::push_cube ? "PushCube-v1" : "PickCube-v1"; }
std::string_view task_name(Task task) { return task == Task::push_cube ? "pushcube" : "pickcube"; }
std::string_view control_mode_name(ControlMode mode) { return kModes[static_cast<int>(mode)]; }
std::string_view reward_mode_name(RewardMode mode) { return kRewards[static_cast<int>(mode)]; }

std::vector<std::string> control_mode_names() {
  std::vector<std::string> out;
  for (std::string_view m : kModes) out.emplace_back(m);
  return out;
}

int obs_dim(Task task) { return task == Task::push_cube ? 35 : 42; }

int act_dim(ControlMode mode) {
  switch (mode) {
    case ControlMode::pd_ee_delta_pos:
      return 4;
    case ControlMode::pd_ee_delta_pose:
      return 7;
    default:
      return 8;
  }
}

}  // namespace mimic::envs::maniskill
