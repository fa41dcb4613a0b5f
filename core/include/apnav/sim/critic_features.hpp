// Ground truth for an asymmetric critic (training only): what the value head may see besides the
// actor's observation. The clearance around the vehicle decides much of an episode's return (a
// crash ends it), but the actor only sees it through its camera's history; a critic that sees it
// directly gives advantages with less noise (Pinto et al. 2018, "Asymmetric actor critic").
#pragma once

#include "apnav/plugin/policy.hpp"

namespace apnav {

/// Rays of the clearance features: 16 azimuths level, 8 at +35 deg and 8 at -35 deg elevation, in
/// the vehicle's yaw frame (azimuth 0 is its heading, counter-clockwise), then one along the velocity.
inline constexpr int kClearanceRays = 33;
/// Feature vector: kClearanceRays clearances (distance from the vehicle's centre to the first
/// surface along each ray, divided by kCriticRayRange and capped at 1), then the speed (m/s).
inline constexpr int kCriticFeatureDim = kClearanceRays + 1;
inline constexpr double kCriticRayRange = 5.0;

/// Writes kCriticFeatureDim values for the env `pv` describes (its world, vehicle). The velocity ray
/// points along the heading when the vehicle is nearly still.
void critic_features(const PrivilegedView& pv, float* out);

}  // namespace apnav
