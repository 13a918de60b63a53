// Golden tests against ManiSkill 3.0.1 itself (tests/testdata/maniskill/golden, README there):
// each run starts mimic's env from the run's exact initial state and steps the recorded actions.
// The controller is compared exactly (same state in, same drive targets out); the physics is
// Bullet, not PhysX, so trajectories are compared with tolerances that say how far apart the two
// simulators may be, and every run's drift is printed (the numbers the issue asks to report).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "../../maniskill_golden.h"
import mimic.core;
import mimic.envs.api;
import mimic.envs.maniskill;
import mimic.physics.bullet;

namespace ms = mimic::envs::maniskill;
using GoldenRun = msgolden::Run;

namespace {

const std::vector<std::string> kRuns{"pushcube/pd_ee_delta_pos/plus_x.csv",
                                     "pushcube/pd_ee_delta_pos/plus_y.csv",
                                     "pushcube/pd_ee_delta_pos/minus_z.csv",
                                     "pushcube/pd_ee_delta_pos/gripper.csv",
                                     "pushcube/pd_ee_delta_pos/zero.csv",
                                     "pushcube/pd_ee_delta_pos/push.csv",
                                     "pushcube/pd_joint_delta_pos/all_plus_minus.csv",
                                     "pushcube/pd_joint_delta_pos/sine.csv",
                                     "pushcube/pd_joint_pos/step_target.csv",
                                     "pushcube/pd_joint_pos/beyond_limit.csv",
                                     "pushcube/pd_ee_delta_pose/rot_axes.csv",
                                     "pushcube/pd_ee_delta_pose/mixed.csv",
                                     "pickcube/pd_ee_delta_pos/plus_x.csv",
                                     "pickcube/pd_ee_delta_pos/plus_y.csv",
                                     "pickcube/pd_ee_delta_pos/minus_z.csv",
                                     "pickcube/pd_ee_delta_pos/gripper.csv",
                                     "pickcube/pd_ee_delta_pos/zero.csv",
                                     "pickcube/pd_ee_delta_pos/grasp_lift.csv",
                                     "pickcube/pd_joint_delta_pos/all_plus_minus.csv",
                                     "pickcube/pd_joint_delta_pos/sine.csv",
                                     "pickcube/pd_joint_pos/step_target.csv",
                                     "pickcube/pd_joint_pos/beyond_limit.csv",
                                     "pickcube/pd_ee_delta_pose/rot_axes.csv",
                                     "pickcube/pd_ee_delta_pose/mixed.csv"};

ms::Task task_of(const std::string& file) {
  return file.rfind("push", 0) == 0 ? ms::Task::push_cube : ms::Task::pick_cube;
}

ms::ControlMode mode_of(const std::string& file) {
  const auto a = file.find('/') + 1, b = file.find('/', a);
  return *ms::parse_control_mode(file.substr(a, b - a));
}

// A golden run replayed in mimic: the env (dense rewards), its data after each step, and the run.
struct Replay {
  GoldenRun run;
  ms::Task task;
  ms::ControlMode mode;
  std::vector<mimic::envs::EnvData> states;  // states[k] = after k steps (k = 0: the initial state)
  int obs_dim = 0;
};

Replay replay(const std::string& file) {
  Replay r{msgolden::load_run(file), task_of(file), mode_of(file), {}, 0};
  ms::ManiSkillOptions o;
  o.task = r.task;
  o.control_mode = r.mode;
  o.reward_mode = ms::RewardMode::dense;
  o.max_steps = 1000;  // the runs step past ManiSkill's 50 (its TimeLimit only flags)
  auto env = ms::make_maniskill_env(o);
  r.obs_dim = env->spec().obs_dim;
  auto d = env->make_data(1);
  env->reset(d, 0);
  std::vector<double> q = r.run.vec(0, "qpos", 9), v = r.run.vec(0, "qvel", 9), aux;
  for (double x : r.run.vec(0, "obj_pose", 7)) q.push_back(x);
  for (const char* c : {"cube_vx", "cube_vy", "cube_vz", "cube_wx", "cube_wy", "cube_wz"}) v.push_back(r.run.at(0, c));
  aux = r.run.vec(0, "goal_pos", 3);
  aux.push_back(0.0);
  for (int k = 0; k < 9; ++k) aux.push_back(q[k]);
  env->set_state(d, 0, q, v, aux);
  r.states.push_back(d);
  const int a_dim = env->spec().act_dim;
  for (int row = 1; row <= r.run.steps(); ++row) {
    const std::vector<double> a = r.run.vec(row, "a", a_dim);
    env->step(d, a);
    r.states.push_back(d);
  }
  return r;
}

double tcp_error(const Replay& r, int row) {
  const double* o = r.states[row].obs.data() + (r.task == ms::Task::push_cube ? 18 : 19);
  double e = 0.0;
  for (int k = 0; k < 3; ++k) e = std::max(e, std::abs(o[k] - r.run.at(row, "tcp_pose" + std::to_string(k))));
  return e;
}

double cube_error(const Replay& r, int row) {
  double e = 0.0;
  for (int k = 0; k < 3; ++k)
    e = std::max(e, std::abs(r.states[row].qpos[ms::kQCube + k] - r.run.at(row, "obj_pose" + std::to_string(k))));
  return e;
}

double joint_error(const Replay& r, int row, int from, int to) {
  double e = 0.0;
  for (int k = from; k < to; ++k)
    e = std::max(e, std::abs(r.states[row].qpos[k] - r.run.at(row, "qpos" + std::to_string(k))));
  return e;
}

}  // namespace

// The controller against ManiSkill's, step by step: from ManiSkill's measured qpos of row k-1
// and the action of row k, mimic's drive targets must be ManiSkill's recorded ones (IK included),
// to 1e-5 rad. This isolates the controllers from the physics. (The TCP target is rebuilt here from
// the recorded float32 qpos; CLIK stops at |e| < 1e-4, so an input rounding can cost an iteration:
// worst 4.7e-6 rad over the 3240 values.)
TEST(ManiSkillGolden, ControllerReproducesDriveTargets) {
  double worst = 0.0;
  int compared = 0;
  for (const std::string& file : kRuns) {
    const GoldenRun run = msgolden::load_run(file);
    const ms::ControlMode mode = mode_of(file);
    for (int row = 1; row <= run.steps(); ++row) {
      const auto q = run.vec(row - 1, "qpos", 9);
      const auto a = run.vec(row, "a", ms::act_dim(mode));
      std::array<double, 9> t{};
      ms::drive_targets(mode, ms::IkSolver::clik, a, q, t);
      for (int k = 0; k < 9; ++k) {
        const double expect = run.at(row, "drive_target" + std::to_string(k));
        EXPECT_NEAR(t[k], expect, 1e-5) << file << " row " << row << " joint " << k;
        worst = std::max(worst, std::abs(t[k] - expect));
        ++compared;
      }
    }
  }
  std::printf("controller vs ManiSkill drive targets: %d values, worst %.3g\n", compared, worst);
}

namespace {

// Bounds on mimic's drift from ManiSkill per run (max over the rows up to `rows`; -1 = all rows):
// TCP and cube position in m, arm joints in rad. They are what Bullet reaches today, with a little
// margin, not what PhysX-fidelity would need; the comments say where the two simulators differ.
struct Bound {
  const char* suffix;
  int rows;
  double tcp, arm, cube;
};
// Free-space arm motion: the drives are backward-Euler in Bullet and TGS in PhysX, which shows
// most on joint 1 (the heaviest, least damped): up to 0.025-0.054 rad and 20 mm of TCP in the
// transients, converging once the target is reached (step_target rows 10 and 20: <= 1 mm).
// Relative EE actions replayed open-loop also accumulate this lag (the scripted runs were closed-loop).
const Bound kBounds[] = {
    {"/plus_x.csv", -1, 0.008, 0.06, 0.001},
    {"/plus_y.csv", -1, 0.010, 0.06, 0.001},
    {"/minus_z.csv", -1, 0.012, 0.07, 0.010},
    {"/gripper.csv", -1, 1e-4, 1e-4, 0.001},
    {"/zero.csv", -1, 1e-4, 1e-4, 0.001},
    {"/push.csv", -1, 0.008, 0.02, 0.006},
    {"/all_plus_minus.csv", -1, 0.010, 0.015, 0.001},
    {"/sine.csv", -1, 0.005, 0.01, 0.001},
    {"/step_target.csv", -1, 0.025, 0.035, 0.001},
    {"/rot_axes.csv", -1, 0.002, 0.03, 0.001},
    {"/mixed.csv", -1, 0.010, 0.07, 0.001},
    // Joint 1 driven to 5.0 rad runs into its 2.8973 limit at ~15 rad/s at step 7 (both stop it
    // there); the impact's coupling into joint 2 is what differs (0.1 rad).
    {"/beyond_limit.csv", -1, 0.09, 0.12, 0.001},
    // KNOWN DEVIATION: the 20-degree-misaligned grasp holds in PhysX but the cube is squeezed out
    // sideways in Bullet during the lift (rows 31-51, cube 27 mm off at the end, no success).
    // Bounded through the approach, the close and the start of the lift (row 30).
    {"/grasp_lift.csv", 30, 0.008, 0.025, 0.004},
};

const Bound& bound_of(const std::string& file) {
  for (const Bound& b : kBounds)
    if (file.ends_with(b.suffix)) return b;
  throw std::runtime_error("no bound for " + file);
}

}  // namespace

// Every run: per-run drift of mimic (Bullet) from ManiSkill (PhysX) from the same initial state
// under the same actions, printed (whole run) and bounded (kBounds).
TEST(ManiSkillGolden, DriftTable) {
  std::printf("%-48s %5s %9s %9s %9s %9s %8s %7s\n", "run", "steps", "tcp[mm]", "arm[rad]", "fing[mm]", "cube[mm]",
              "|dr|", "success");
  for (const std::string& file : kRuns) {
    const Replay r = replay(file);
    const Bound& b = bound_of(file);
    double tcp = 0.0, arm = 0.0, finger = 0.0, cube = 0.0, rew = 0.0;
    double btcp = 0.0, barm = 0.0, bcube = 0.0;
    int success_mismatch = 0;
    for (int row = 1; row <= r.run.steps(); ++row) {
      tcp = std::max(tcp, tcp_error(r, row));
      arm = std::max(arm, joint_error(r, row, 0, 7));
      finger = std::max(finger, joint_error(r, row, 7, 9));
      cube = std::max(cube, cube_error(r, row));
      rew = std::max(rew, std::abs(r.states[row].reward[0] - r.run.at(row, "reward_dense")));
      success_mismatch += (r.states[row].success[0] != 0) != (r.run.at(row, "success") != 0.0);
      if (b.rows < 0 || row <= b.rows) {
        btcp = std::max(btcp, tcp_error(r, row));
        barm = std::max(barm, joint_error(r, row, 0, 7));
        bcube = std::max(bcube, cube_error(r, row));
      }
    }
    std::printf("%-48s %5d %9.2f %9.4f %9.2f %9.2f %8.3f %7d\n", file.c_str(), r.run.steps(), 1e3 * tcp, arm,
                1e3 * finger, 1e3 * cube, rew, success_mismatch);
    EXPECT_LT(btcp, b.tcp) << file;
    EXPECT_LT(barm, b.arm) << file;
    EXPECT_LT(bcube, b.cube) << file;
    if (!file.ends_with("/grasp_lift.csv")) {
      EXPECT_LT(1e3 * finger, 4.0) << file;    // fingers within 4 mm (free closing within 1 mm)
      EXPECT_EQ(success_mismatch, 0) << file;  // push.csv: success from the same step (36) as ManiSkill
    }
  }
}

// MIMIC_GOLDEN_DUMP=<run> (e.g. pushcube/pd_joint_pos/beyond_limit.csv) prints that run row by
// row: mimic's and ManiSkill's qpos, TCP, cube and dense reward.
TEST(ManiSkillGolden, DumpOneRun) {
  const char* file = std::getenv("MIMIC_GOLDEN_DUMP");
  if (file == nullptr) GTEST_SKIP() << "set MIMIC_GOLDEN_DUMP=<task>/<mode>/<run>.csv";
  const Replay r = replay(file);
  const int tcp0 = r.task == ms::Task::push_cube ? 18 : 19;
  for (int row = 0; row <= r.run.steps(); ++row) {
    const auto& d = r.states[row];
    std::printf("row %d\n  q mimic", row);
    for (int k = 0; k < 9; ++k) std::printf(" %8.4f", d.qpos[k]);
    std::printf("\n  q mani ");
    for (int k = 0; k < 9; ++k) std::printf(" %8.4f", r.run.at(row, "qpos" + std::to_string(k)));
    std::printf("\n  tcp %8.4f %8.4f %8.4f | %8.4f %8.4f %8.4f  cube %8.4f %8.4f %8.4f | %8.4f %8.4f %8.4f\n",
                d.obs[tcp0], d.obs[tcp0 + 1], d.obs[tcp0 + 2], r.run.at(row, "tcp_pose0"), r.run.at(row, "tcp_pose1"),
                r.run.at(row, "tcp_pose2"), d.qpos[ms::kQCube], d.qpos[ms::kQCube + 1], d.qpos[ms::kQCube + 2],
                r.run.at(row, "obj_pose0"), r.run.at(row, "obj_pose1"), r.run.at(row, "obj_pose2"));
    if (row > 0)
      std::printf("  reward %8.4f %8.4f  grasped %g %g  success %d %g\n", d.reward[0], r.run.at(row, "reward_dense"),
                  d.aux[ms::kAuxGrasped], r.run.at(row, "agent_is_grasping"), d.success[0], r.run.at(row, "success"));
  }
}
