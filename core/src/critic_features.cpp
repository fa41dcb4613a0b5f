#include "apnav/sim/critic_features.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "apnav/math.hpp"
#include "apnav/sim/types.hpp"
#include "apnav/world.hpp"

namespace apnav {
namespace {

struct UnitRays {
  std::array<Vec3, kClearanceRays - 1> dirs;  // in the yaw frame
  UnitRays() {
    const double elevation = 35.0 * M_PI / 180.0;
    for (int k = 0; k < 16; ++k) {
      const double az = 2.0 * M_PI * k / 16;
      dirs[static_cast<std::size_t>(k)] = Vec3(std::cos(az), std::sin(az), 0.0);
    }
    for (int k = 0; k < 16; ++k) {
      const double az = 2.0 * M_PI * (k % 8) / 8, el = k < 8 ? elevation : -elevation;
      dirs[static_cast<std::size_t>(16 + k)] = Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
  }
};

}  // namespace

void critic_features(const PrivilegedView& pv, float* out) {
  static const UnitRays rays;
  const VehicleState& v = *pv.vehicle;
  const RayScene& scene = pv.world->ray_scene();
  const Mat3 R = vehicle_quat(v.attitude).toRotationMatrix();
  const auto clearance = [](float t) { return static_cast<float>(std::min(1.0, static_cast<double>(t) / kCriticRayRange)); };
  float t[16];
  for (int p = 0; p < 2; ++p) {
    RayPacket16 packet;
    for (int k = 0; k < 16; ++k) {
      const Vec3 d = R * rays.dirs[static_cast<std::size_t>(16 * p + k)];
      packet.set(k, v.position.cast<float>(), d.cast<float>(), static_cast<float>(kCriticRayRange));
    }
    if (scene.empty())
      std::fill(t, t + 16, INFINITY);
    else
      scene.intersect16(packet, t);
    for (int k = 0; k < 16; ++k) out[16 * p + k] = clearance(t[k]);
  }
  const double speed = v.velocity.norm();
  const Vec3 along = speed > 0.05 ? Vec3(v.velocity / speed) : Vec3(R * Vec3::UnitX());
  out[kClearanceRays - 1] =
      scene.empty() ? 1.0f
                    : clearance(scene.intersect1(v.position.cast<float>(), along.cast<float>(), static_cast<float>(kCriticRayRange)));
  out[kClearanceRays] = static_cast<float>(speed);
}

}  // namespace apnav
