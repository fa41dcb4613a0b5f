// apnav.dynamics.quadrotor: 6-DoF rigid body driven by four rotors.
//
// Each physics step: wrench command -> motor references through the inverse allocation matrix
// (rotor positions from the URDF) -> clamp to the thrust limits -> first-order lag on rotor speed
// (sqrt of thrust, fast spin-down) -> wrench from the actual thrusts + drag + random disturbance ->
// semi-implicit Euler on velocity/position and on body rates, exponential map on the attitude
// (quaternion renormalised every step).
#include <Eigen/LU>
#include <cmath>

#include "apnav/error.hpp"
#include "apnav/plugin/sim_plugins.hpp"

namespace apnav::plugins {

struct DisturbanceConfig {
  std::string distribution = "gaussian";
  double probability = 0.05;
  double force = 5.0;
  double torque = 0.03;
  template <class A>
  void describe(A& a) {
    using namespace config;
    a("distribution", distribution,
      "gaussian: N(0, force^2) per axis (the paper's sigma_w = 5 N); uniform: U(-force, force) per axis "
      "(the reference: 4.75 N, 0.03 N m); none",
      one_of({"gaussian", "uniform", "none"}));
    a("probability", probability, "chance per physics step that a disturbance acts during that step",
      between(0.0, 1.0));
    a("force", force, "force scale per axis (N): sigma or half-range", at_least(0.0));
    a("torque", torque, "torque scale per axis (N m): sigma or half-range", at_least(0.0));
  }
};

struct QuadrotorDynamicsConfig {
  std::vector<std::string> rotor_links = {"rotor_0", "rotor_1", "rotor_2", "rotor_3"};
  std::vector<int> rotor_spin = {1, -1, 1, -1};
  double torque_coefficient = 0.07;
  double thrust_min = 0.1;
  double thrust_max = 10.0;
  std::array<double, 2> motor_time_constant_up = {0.05, 0.08};
  double motor_time_constant_down = 0.005;
  std::string initial_motor_thrust = "hover";
  std::array<double, 3> linear_drag = {0.0, 0.0, 0.0};
  std::array<double, 3> quadratic_drag = {0.0, 0.0, 0.0};
  std::array<double, 3> angular_drag = {0.0, 0.0, 0.0};
  double initial_velocity = 0.2;
  double initial_body_rates = 0.2;
  DisturbanceConfig disturbance;

  template <class A>
  void describe(A& a) {
    using namespace config;
    a("rotor_links", rotor_links, "URDF links at the rotor centres (their positions set the allocation)");
    a("rotor_spin", rotor_spin, "per rotor: +1 spins counter-clockwise seen from above (reaction torque -z), -1 clockwise");
    a("torque_coefficient", torque_coefficient, "yaw reaction torque per newton of thrust (m)", at_least(0.0));
    a("thrust_min", thrust_min, "lowest thrust per rotor (N)", at_least(0.0));
    a("thrust_max", thrust_max, "highest thrust per rotor (N)", greater_than(0.0));
    a("motor_time_constant_up", motor_time_constant_up,
      "[min, max] of the spin-up time constant (s), drawn per rotor per episode", at_least(0.0));
    a("motor_time_constant_down", motor_time_constant_down, "spin-down time constant (s)", at_least(0.0));
    a("initial_motor_thrust", initial_motor_thrust,
      "hover: rotors start at hover thrust; random: uniform in [thrust_min, thrust_max] (the reference)",
      one_of({"hover", "random"}));
    a("linear_drag", linear_drag, "body-frame linear drag coefficients (N s/m)", at_least(0.0));
    a("quadratic_drag", quadratic_drag, "body-frame quadratic drag coefficients (N s^2/m^2)", at_least(0.0));
    a("angular_drag", angular_drag, "body-frame angular drag coefficients (N m s)", at_least(0.0));
    a("initial_velocity", initial_velocity, "initial world velocity, uniform in +-value per axis (m/s)", at_least(0.0));
    a("initial_body_rates", initial_body_rates, "initial body rates, uniform in +-value per axis (rad/s)", at_least(0.0));
    a("disturbance", disturbance, "random disturbance wrench");
  }
  std::string validate() const {
    if (rotor_links.size() != 4) return "rotor_links: this model has exactly 4 rotors";
    if (rotor_spin.size() != 4) return "rotor_spin: expected 4 entries";
    for (int s : rotor_spin)
      if (s != 1 && s != -1) return "rotor_spin: each entry must be +1 or -1";
    if (thrust_min > thrust_max) return "thrust_min must not exceed thrust_max";
    if (motor_time_constant_up[0] > motor_time_constant_up[1]) return "motor_time_constant_up: min exceeds max";
    return {};
  }
};

class QuadrotorDynamics final : public Dynamics {
 public:
  using Config = QuadrotorDynamicsConfig;
  explicit QuadrotorDynamics(const Config& c)
      : c_(c),
        random_start_(c.initial_motor_thrust == "random"),
        disturb_(c.disturbance.distribution != "none" && c.disturbance.probability > 0.0),
        gaussian_(c.disturbance.distribution == "gaussian") {}

  struct State final : PluginState {
    std::array<double, 4> thrust{};     // actual per-rotor thrust (N)
    std::array<double, 4> tau_up{};     // this episode's spin-up time constants
  };

  void bind(const RobotModel& robot) override {
    mass_ = robot.mass();
    inertia_ = robot.inertia();
    inertia_inv_ = inertia_.inverse();
    Eigen::Matrix4d A;
    for (int i = 0; i < 4; ++i) {
      const std::string& link = c_.rotor_links[static_cast<std::size_t>(i)];
      if (!robot.has_link(link))
        (void)robot.link(link);  // throws ModelError listing the links
      const Vec3 p = robot.link_pose(link).translation() - robot.center_of_mass();
      A(0, i) = 1.0;
      A(1, i) = p.y();
      A(2, i) = -p.x();
      A(3, i) = -c_.rotor_spin[static_cast<std::size_t>(i)] * c_.torque_coefficient;
    }
    Eigen::FullPivLU<Eigen::Matrix4d> lu(A);
    if (!lu.isInvertible())
      throw ModelError(robot.source() + ": rotor layout of links " + c_.rotor_links[0] + ".. gives a singular "
                       "allocation matrix (rotors must not be collinear)");
    alloc_ = A;
    alloc_inv_ = lu.inverse();
    // Rotor thrusts that hold the vehicle level (unequal when the CoM is off the rotor centre).
    hover_thrusts_ = alloc_inv_ * Eigen::Vector4d(mass_ * kGravity, 0.0, 0.0, 0.0);
    if (4.0 * c_.thrust_max < mass_ * kGravity)
      throw ModelError(robot.source() + ": total mass " + std::to_string(mass_) +
                       " kg cannot hover with 4 x thrust_max = " + std::to_string(4 * c_.thrust_max) + " N");
  }

  std::unique_ptr<PluginState> make_state() const override { return std::make_unique<State>(); }

  void reset(PluginState& ps, VehicleState& v, Rng& rng) const override {
    auto& s = state_as<State>(ps);
    for (int i = 0; i < 4; ++i) {
      s.tau_up[i] = rng.uniform(c_.motor_time_constant_up[0], c_.motor_time_constant_up[1]);
      s.thrust[i] = random_start_ ? rng.uniform(c_.thrust_min, c_.thrust_max)
                                  : std::clamp(hover_thrusts_[i], c_.thrust_min, c_.thrust_max);
    }
    for (int k = 0; k < 3; ++k) {
      v.velocity[k] = rng.uniform(-c_.initial_velocity, c_.initial_velocity);
      v.body_rates[k] = rng.uniform(-c_.initial_body_rates, c_.initial_body_rates);
    }
  }

  void step(PluginState& ps, VehicleState& v, const Wrench& cmd, double dt, Rng& rng) const override {
    auto& s = state_as<State>(ps);
    // Motor references from the commanded collective thrust and torques.
    const Eigen::Vector4d ref = alloc_inv_ * Eigen::Vector4d(cmd.force.z(), cmd.torque.x(), cmd.torque.y(), cmd.torque.z());
    Eigen::Vector4d f;
    for (int i = 0; i < 4; ++i) {
      const double target = std::clamp(ref[i], c_.thrust_min, c_.thrust_max);
      const double n = std::sqrt(s.thrust[i]);
      const double n_ref = std::sqrt(target);
      const double tau = n_ref < n ? c_.motor_time_constant_down : s.tau_up[i];
      const double n_next = n + dt / (dt + tau) * (n_ref - n);  // discrete first-order lag, stable for any dt
      s.thrust[i] = n_next * n_next;
      f[i] = s.thrust[i];
    }
    const Eigen::Vector4d w = alloc_ * f;  // (fz, tx, ty, tz)

    const Mat3 R = v.attitude.toRotationMatrix();
    const Vec3 v_B = R.transpose() * v.velocity;
    Vec3 force_B(0.0, 0.0, w[0]);
    Vec3 torque_B(w[1], w[2], w[3]);
    for (int k = 0; k < 3; ++k) {
      force_B[k] -= c_.linear_drag[k] * v_B[k] + c_.quadratic_drag[k] * v_B[k] * std::abs(v_B[k]);
      torque_B[k] -= c_.angular_drag[k] * v.body_rates[k];
    }
    if (disturb_ && rng.bernoulli(c_.disturbance.probability)) {
      const bool gauss = gaussian_;
      for (int k = 0; k < 3; ++k) {
        force_B[k] += gauss ? rng.normal(0.0, c_.disturbance.force) : rng.uniform(-c_.disturbance.force, c_.disturbance.force);
        torque_B[k] += gauss ? rng.normal(0.0, c_.disturbance.torque)
                             : rng.uniform(-c_.disturbance.torque, c_.disturbance.torque);
      }
    }

    // Semi-implicit Euler: velocities first, then positions/attitude with the new velocities.
    const Vec3 accel = R * force_B / mass_ - Vec3(0.0, 0.0, kGravity);
    v.velocity += accel * dt;
    v.position += v.velocity * dt;
    const Vec3& wb = v.body_rates;
    const Vec3 wdot = inertia_inv_ * (torque_B - wb.cross(inertia_ * wb));
    v.body_rates += wdot * dt;
    const Vec3 dtheta = v.body_rates * dt;
    const double angle = dtheta.norm();
    if (angle > 1e-12) v.attitude = v.attitude * Quat(Eigen::AngleAxisd(angle, dtheta / angle));
    v.attitude.normalize();
  }

  double total_thrust(const PluginState& ps) const override {
    const auto& s = state_as<State>(ps);
    return s.thrust[0] + s.thrust[1] + s.thrust[2] + s.thrust[3];
  }

 private:
  Config c_;
  bool random_start_;
  bool disturb_;
  bool gaussian_;
  double mass_ = 1.0;
  Eigen::Vector4d hover_thrusts_ = Eigen::Vector4d::Zero();
  Mat3 inertia_ = Mat3::Identity();
  Mat3 inertia_inv_ = Mat3::Identity();
  Eigen::Matrix4d alloc_ = Eigen::Matrix4d::Identity();
  Eigen::Matrix4d alloc_inv_ = Eigen::Matrix4d::Identity();
};

}  // namespace apnav::plugins

APNAV_PLUGIN(apnav::plugins::QuadrotorDynamics, "apnav.dynamics.quadrotor",
             "quadrotor rigid body: allocation, first-order motors, drag, random disturbances")
