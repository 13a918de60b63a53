module;
#include <numbers>
#include <vector>
module mimic.envs.inverted_pendulum;
import mimic.physics.bullet;

namespace mimic::envs::inverted_pendulum {

namespace bt = physics::bullet;

bt::ArticulationDesc inverted_pendulum_model(bool legacy) {
  // MuJoCo 2.2.2 compiled values (golden/model_constants.txt), or 2.1.0's cylinder rule. The
  // cart never rotates, so only its mass matters; the pole turns about y only, so only I_yy does.
  const double cart_mass = legacy ? 9.4247779607693811 : 10.471975511965979;
  const double pole_mass = legacy ? 4.8953898966625768 : 5.0185916413633063;
  const double pole_iyy = legacy ? 0.17476749237246902 : 0.18874976687308845;
  bt::ArticulationDesc d;
  d.chain.gravity = {0.0, 0.0, -9.81};
  d.chain.links.push_back(
      {bt::JointType::prismatic,
       {1.0, 0.0, 0.0},
       {0.0, 0.0, 0.0},
       {cart_mass, {0.0, 0.0, 0.0}, {0.048171087355043531, 0.12671090369478843, 0.12671090369478843}}});
  // The pole's fromto ends 1 mm off the axis: COM (0.0005, 0, 0.3) from the hinge.
  d.chain.links.push_back({bt::JointType::revolute,
                           {0.0, 1.0, 0.0},
                           {0.0, 0.0, 0.0},
                           {pole_mass, {0.0005, 0.0, 0.3}, {pole_iyy, pole_iyy, 0.0059070042064090326}}});
  bt::DofParams slider;
  slider.damping = 1.0;
  slider.gear = kGear;
  slider.ctrl_low = -kCtrlLimit;
  slider.ctrl_high = kCtrlLimit;
  slider.limited = true;
  slider.range_low = -1.0;
  slider.range_high = 1.0;
  bt::DofParams hinge;
  hinge.damping = 1.0;
  hinge.limited = true;
  hinge.range_low = -std::numbers::pi / 2.0;  // range="-90 90" in degrees
  hinge.range_high = std::numbers::pi / 2.0;
  d.dofs = {slider, hinge};
  d.timestep = 0.02;
  d.substeps = 2;
  return d;
}

}  // namespace mimic::envs::inverted_pendulum
