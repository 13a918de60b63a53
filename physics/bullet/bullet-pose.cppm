module;
#include <array>
export module mimic.physics.bullet:pose;

export namespace mimic::physics::bullet {

/// A unit quaternion (w, x, y, z), SAPIEN's order (Bullet's btQuaternion is x, y, z, w).
using Quat = std::array<double, 4>;
/// A 3-vector.
using Vec3 = std::array<double, 3>;

/// A rigid transform: rotate by q, then translate by p. Maps child-frame coordinates to parent.
struct Pose {
  Vec3 p{0.0, 0.0, 0.0};
  Quat q{1.0, 0.0, 0.0, 0.0};
};

/// Hamilton product a * b (apply b first, then a). The sign is the plain product's, never
/// canonicalised: chains of products keep PhysX's quaternion signs.
Quat quat_multiply(const Quat& a, const Quat& b);
/// The conjugate (the inverse of a unit quaternion).
Quat quat_conjugate(const Quat& q);
/// Rotates v by q.
Vec3 quat_rotate(const Quat& q, const Vec3& v);
/// Row-major 3x3 rotation matrix of q.
std::array<double, 9> quat_to_matrix(const Quat& q);
/// Rotation about the unit axis `axis` by `angle`.
Quat quat_from_axis_angle(const Vec3& axis, double angle);
/// PyTorch3D's euler_angles_to_matrix(angles, "XYZ") as a quaternion: R = Rx(a0) Ry(a1) Rz(a2)
/// (what ManiSkill's pd_ee_delta_pose turns its rotation action into), w >= 0.
Quat quat_from_euler_xyz(const Vec3& angles);
/// a * b: the pose of frame b given in frame a, expressed in a's parent.
Pose compose(const Pose& a, const Pose& b);
/// The inverse transform.
Pose inverse(const Pose& a);

}  // namespace mimic::physics::bullet
