// Robot descriptions: any bytes parsed as a URDF end in a RobotModel or an apnav::ModelError.
#pragma once

#include <string>
#include <string_view>

#include "apnav/error.hpp"
#include "apnav/robot_model.hpp"

namespace apnav::fuzz {

inline void urdf_input(std::string_view in) {
  try {
    const apnav::RobotModel m = apnav::RobotModel::parse(std::string(in), "fuzz.urdf");
    (void)m.summary();
  } catch (const apnav::Error&) {
  }
}

}  // namespace apnav::fuzz
