module;
#include <array>
#include <cmath>
#include <span>
#include <string_view>
module mimic.physics.bullet;
import :panda_urdf;
import mimic.core;

namespace mimic::physics::bullet {
namespace {

constexpr std::array<std::string_view, kPandaLinks> kLinkNames{
    "panda_link0",    "panda_link1",      "panda_link2",       "panda_link3",          "panda_link4",
    "panda_link5",    "panda_link6",      "panda_link7",       "panda_link8",          "panda_hand",
    "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger", "panda_leftfinger_pad", "panda_rightfinger_pad"};

Quat about_x(double angle) { return {std::cos(0.5 * angle), std::sin(0.5 * angle), 0.0, 0.0}; }
Quat about_z(double angle) { return {std::cos(0.5 * angle), 0.0, 0.0, std::sin(0.5 * angle)}; }

// Link k+1 from link k: the joint origin (xyz, roll), then the rotation q about the new +z.
Pose arm_step(const Pose& parent, int joint, double q) {
  const urdf::ArmJoint& j = urdf::kArmJoints[joint];
  const Pose origin{j.xyz, about_x(j.roll)};
  return compose(compose(parent, origin), Pose{{0.0, 0.0, 0.0}, about_z(q)});
}

// link7 -> hand: panda_joint8 (translation) then panda_hand_joint (yaw).
Pose hand_from_link7(const Pose& link7) {
  const Pose link8 = compose(link7, Pose{{0.0, 0.0, urdf::kLink8Z}, {1.0, 0.0, 0.0, 0.0}});
  return compose(link8, Pose{{0.0, 0.0, 0.0}, about_z(urdf::kHandYaw)});
}

Pose translated(const Pose& frame, const Vec3& t) { return compose(frame, Pose{t, {1.0, 0.0, 0.0, 0.0}}); }

}  // namespace

std::string_view panda_link_name(PandaLink link) { return kLinkNames[static_cast<int>(link)]; }

void panda_link_poses(std::span<const double> q, std::span<Pose> poses) {
  core::check(q.size() == kPandaDofs && poses.size() == kPandaLinks,
              "panda_link_poses: needs 9 joint positions and 15 poses");
  poses[0] = Pose{};
  for (int k = 0; k < kPandaArmDofs; ++k) poses[k + 1] = arm_step(poses[k], k, q[k]);
  const auto at = [&](PandaLink l) -> Pose& { return poses[static_cast<int>(l)]; };
  at(PandaLink::link8) = translated(at(PandaLink::link7), {0.0, 0.0, urdf::kLink8Z});
  at(PandaLink::hand) = hand_from_link7(at(PandaLink::link7));
  at(PandaLink::tcp) = translated(at(PandaLink::hand), {0.0, 0.0, urdf::kTcpZ});
  // The prismatic fingers slide along +y (left) and -y (right) of the hand.
  at(PandaLink::leftfinger) = translated(at(PandaLink::hand), {0.0, q[7], urdf::kFingerZ});
  at(PandaLink::rightfinger) = translated(at(PandaLink::hand), {0.0, -q[8], urdf::kFingerZ});
  at(PandaLink::leftfinger_pad) = translated(at(PandaLink::leftfinger), {0.0, 0.0, urdf::kPadZ});
  at(PandaLink::rightfinger_pad) = translated(at(PandaLink::rightfinger), {0.0, 0.0, urdf::kPadZ});
}

Pose panda_tcp_pose(std::span<const double> q_arm) {
  core::check(q_arm.size() >= kPandaArmDofs, "panda_tcp_pose: needs 7 arm joint positions");
  Pose link{};
  for (int k = 0; k < kPandaArmDofs; ++k) link = arm_step(link, k, q_arm[k]);
  return translated(hand_from_link7(link), {0.0, 0.0, urdf::kTcpZ});
}

void panda_tcp_jacobian(std::span<const double> q_arm, std::span<double> jacobian) {
  core::check(q_arm.size() >= kPandaArmDofs && jacobian.size() == 6 * kPandaArmDofs,
              "panda_tcp_jacobian: needs 7 arm joint positions and a 6 x 7 output");
  std::array<Pose, kPandaArmDofs> links;
  Pose link{};
  for (int k = 0; k < kPandaArmDofs; ++k) {
    link = arm_step(link, k, q_arm[k]);
    links[k] = link;
  }
  const Vec3 tip = translated(hand_from_link7(link), {0.0, 0.0, urdf::kTcpZ}).p;
  for (int k = 0; k < kPandaArmDofs; ++k) {
    // Revolute about the link's own +z through its origin: v = z x (tip - o), w = z.
    const Vec3 z = quat_rotate(links[k].q, {0.0, 0.0, 1.0});
    const Vec3 r{tip[0] - links[k].p[0], tip[1] - links[k].p[1], tip[2] - links[k].p[2]};
    const double col[6] = {
        z[1] * r[2] - z[2] * r[1], z[2] * r[0] - z[0] * r[2], z[0] * r[1] - z[1] * r[0], z[0], z[1], z[2]};
    for (int row = 0; row < 6; ++row) jacobian[row * kPandaArmDofs + k] = col[row];
  }
}

}  // namespace mimic::physics::bullet
