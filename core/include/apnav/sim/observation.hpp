// The policy's state vector (docs/OBSERVATIONS.md). One assembly serves the simulator (with the
// scenario's observation noise) and a robot running the policy (apnav node policy, without), so the
// deployed network sees exactly the layout it was trained on.
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "apnav/math.hpp"
#include "apnav/rng.hpp"
#include "apnav/scenario.hpp"
#include "apnav/sim/perception.hpp"
#include "apnav/sim/types.hpp"

namespace apnav {

/// The fixed part of the observation vector, before the depth latent.
inline constexpr int kStateBaseDim = 20;

/// One named block of the observation vector.
struct ObservationField {
  std::string name;
  int size;
  std::string meaning;
};
/// The observation vector's blocks in order (the depth latent last, `latent_dim` wide).
std::vector<ObservationField> observation_layout(int latent_dim);

/// Observation noise to apply, or none (noise == nullptr or rng == nullptr).
struct ObservationNoise {
  const ObservationSettings* settings = nullptr;
  Rng* rng = nullptr;
};

/// Writes kStateBaseDim + latent.size() values to `out`: the goal in the vehicle frame, roll,
/// pitch, body velocities and rates, measured camera angles, the previous action (physical units)
/// and the depth latent.
void assemble_state(const VehicleState& vehicle, const Vec3& goal, const GimbalState& gimbal,
                    const std::array<double, 6>& previous_action, std::span<const float> latent,
                    const ObservationNoise& noise, float* out);

}  // namespace apnav
