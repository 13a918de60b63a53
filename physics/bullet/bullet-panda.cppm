module;
#include <array>
#include <span>
#include <string_view>
export module mimic.physics.bullet:panda;
import :pose;

export namespace mimic::physics::bullet {

/// Arm joints (panda_joint1..7).
inline constexpr int kPandaArmDofs = 7;
/// Active joints in ManiSkill's qpos order: joint1..7, finger_joint1, finger_joint2.
inline constexpr int kPandaDofs = 9;
/// Links in SAPIEN's order (see PandaLink).
inline constexpr int kPandaLinks = 15;

/// The 15 links of panda_v2.urdf in SAPIEN's order (the order of constants.txt's `links`).
enum class PandaLink : int {
  link0,
  link1,
  link2,
  link3,
  link4,
  link5,
  link6,
  link7,
  link8,
  hand,
  tcp,
  leftfinger,
  rightfinger,
  leftfinger_pad,
  rightfinger_pad,
};

/// Lower joint limits (9), panda_v2.urdf.
inline constexpr std::array<double, kPandaDofs> kPandaLower{-2.8973, -1.7628, -2.8973, -3.0718, -2.8973,
                                                            -0.0175, -2.8973, 0.0,     0.0};
/// Upper joint limits (9), panda_v2.urdf.
inline constexpr std::array<double, kPandaDofs> kPandaUpper{2.8973, 1.7628, 2.8973, -0.0698, 2.8973,
                                                            3.7525, 2.8973, 0.04,   0.04};
/// ManiSkill's rest keyframe (0, pi/8, 0, -5pi/8, 0, 3pi/4, pi/4, 0.04, 0.04).
inline constexpr std::array<double, kPandaDofs> kPandaRest{
    0.0, 0.39269908169872414, 0.0, -1.9634954084936207, 0.0, 2.3561944901923448, 0.78539816339744828, 0.04, 0.04};
/// World position of panda_link0 (the base is unrotated, so base axes are world axes).
inline constexpr Vec3 kPandaBaseWorld{-0.615, 0.0, 0.0};

/// The URDF name of a link ("panda_link0", ..., "panda_hand_tcp", ...).
std::string_view panda_link_name(PandaLink link);

/// Poses of all 15 links in the base frame at joint positions `q` (9), each the product of the
/// URDF transforms from the base, so quaternion signs are those SAPIEN reports (rest TCP
/// (0, +1, 0, 0)). `poses` has kPandaLinks entries, indexed by PandaLink.
void panda_link_poses(std::span<const double> q, std::span<Pose> poses);

/// The panda_hand_tcp pose in the base frame from the 7 arm joints (the fingers do not move it).
Pose panda_tcp_pose(std::span<const double> q_arm);

/// The TCP's geometric Jacobian (6 x 7, row-major) at the 7 arm joints: rows are the linear
/// velocity of the TCP point and the angular velocity, both in base axes (constants.txt's
/// `tcp_jacobian_6x7`).
void panda_tcp_jacobian(std::span<const double> q_arm, std::span<double> jacobian);

}  // namespace mimic::physics::bullet
