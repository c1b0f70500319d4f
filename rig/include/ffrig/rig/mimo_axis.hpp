// What one axis's processes of a multi-axis rig know of the stage (issue 26,
// docs/_incoming/mimorig.md): the model (Cfb, the structure of Cff, the axes' names), which
// axis they serve and every axis's reference (a coupling entry of Cff reads another axis's r,
// known in advance). ffrig-controller --axis runs row `axis` of the loop with it
// (MimoAxisController, the code MimoLoop runs in-process).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "ffrig/mimo_stage.hpp"

namespace ffrig::rig {

struct MimoAxisSetup {
  MimoLoopModel model;
  std::size_t axis = 0;
  std::vector<std::vector<double>> reference;  ///< r of every axis, [axis][k]
  /// Axis 0's bus, where the plant's FFRIG_STAGE_Y (every axis's y(k)) travels; "": this
  /// controller's own bus (one LCM instance for every axis, e.g. memq:// in the unit tests).
  std::string stage_bus_url;
  const std::string& name() const { return model.axis_names.at(axis); }
};

}  // namespace ffrig::rig
