module;
#include <array>
// Internal partition: the numbers of ManiSkill's panda_v2.urdf (docs/manipulation.md Part A §2, the
// URDF of mani-skill 3.0.1) that both the kinematics and the Bullet body are built from, so the
// two can never disagree. Frames are URDF link frames; quaternions are (w, x, y, z).
module mimic.physics.bullet:panda_urdf;

namespace mimic::physics::bullet::urdf {

inline constexpr double kHalfPi = 1.5707963267948966;
inline constexpr double kQuarterPi = 0.7853981633974483;

/// One URDF joint of the arm chain: origin (xyz, roll about x only; pitch and yaw are 0 for every
/// arm joint) and a revolute axis that is always the child's +z.
struct ArmJoint {
  std::array<double, 3> xyz;
  double roll;
};

/// panda_joint1..7 (parent link k -> child link k+1).
inline constexpr std::array<ArmJoint, 7> kArmJoints{{
    {{0.0, 0.0, 0.333}, 0.0},
    {{0.0, 0.0, 0.0}, -kHalfPi},
    {{0.0, -0.316, 0.0}, kHalfPi},
    {{0.0825, 0.0, 0.0}, kHalfPi},
    {{-0.0825, 0.384, 0.0}, -kHalfPi},
    {{0.0, 0.0, 0.0}, kHalfPi},
    {{0.088, 0.0, 0.0}, kHalfPi},
}};

inline constexpr double kLink8Z = 0.107;         // panda_joint8: link7 -> link8, translation only
inline constexpr double kHandYaw = -kQuarterPi;  // panda_hand_joint: link8 -> hand, rpy (0, 0, -pi/4)
inline constexpr double kTcpZ = 0.1034;          // panda_hand_tcp_joint: hand -> tcp
inline constexpr double kFingerZ = 0.0584;       // panda_finger_joint1/2 origin in the hand frame
inline constexpr double kPadZ = 0.0455;          // *_pad_joint origin in the finger frame

/// An <inertial>: mass, COM and the full tensor about the COM in the link frame (rpy = 0).
struct Inertial {
  double mass;
  std::array<double, 3> com;
  double ixx, ixy, ixz, iyy, iyz, izz;
};

/// link0..link7, panda_hand, left finger, right finger (Gaz et al.'s identified values).
inline constexpr std::array<Inertial, 11> kInertials{{
    {0.629769, {-0.041018, -0.00014, 0.049974}, 0.00315, 8.2904e-07, 0.00015, 0.00388, 8.2299e-06, 0.004285},
    {4.970684, {0.003875, 0.002081, -0.04762}, 0.70337, -0.000139, 0.006772, 0.70661, 0.019169, 0.009117},
    {0.646926, {-0.003141, -0.02872, 0.003495}, 0.007962, -0.003925, 0.010254, 0.02811, 0.000704, 0.025995},
    {3.228604, {2.7518e-02, 3.9252e-02, -6.6502e-02}, 0.037242, -0.004761, -0.011396, 0.036155, -0.012805, 0.01083},
    {3.587895, {-5.317e-02, 1.04419e-01, 2.7454e-02}, 0.025853, 0.007796, -0.001332, 0.019552, 0.008641, 0.028323},
    {1.225946, {-1.1953e-02, 4.1065e-02, -3.8437e-02}, 0.035549, -0.002117, -0.004037, 0.029474, 0.000229, 0.008627},
    {1.666555, {6.0149e-02, -1.4117e-02, -1.0517e-02}, 0.001964, 0.000109, -0.001158, 0.004354, 0.000341, 0.005433},
    {0.735522, {1.0517e-02, -4.252e-03, 6.1597e-02}, 0.012516, -0.000428, -0.001196, 0.010027, -0.000741, 0.004815},
    {0.73, {-0.01, 0.0, 0.03}, 0.001, 0.0, 0.0, 0.0025, 0.0, 0.0017},
    {0.015, {0.0, 0.0, 0.0}, 2.3749999999999997e-06, 0.0, 0.0, 2.3749999999999997e-06, 0.0, 7.5e-07},
    {0.015, {0.0, 0.0, 0.0}, 2.3749999999999997e-06, 0.0, 0.0, 2.3749999999999997e-06, 0.0, 7.5e-07},
}};

/// A collision box of a finger in the left finger's frame (the right finger mirrors y and the roll).
struct FingerBox {
  std::array<double, 3> center;
  double roll;
  std::array<double, 3> size;  // full edge lengths
};

/// screw mount, carriage sledge, diagonal finger, rubber tip (panda_v2.urdf <collision> boxes).
inline constexpr std::array<FingerBox, 4> kFingerBoxes{{
    {{0.0, 18.5e-3, 11e-3}, 0.0, {22e-3, 15e-3, 20e-3}},
    {{0.0, 6.8e-3, 2.2e-3}, 0.0, {22e-3, 8.8e-3, 3.8e-3}},
    {{0.0, 15.9e-3, 28.35e-3}, 0.5235987755982988, {17.5e-3, 7e-3, 23.5e-3}},
    {{0.0, 7.58e-3, 45.25e-3}, 0.0, {17.5e-3, 15.2e-3, 18.5e-3}},
}};

}  // namespace mimic::physics::bullet::urdf
