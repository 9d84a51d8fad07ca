#include "silbench/sim/physics/cluster_config.h"

namespace silbench::sim {
namespace {

using check::InRange;
using check::Positive;
using check::RangeWithin;

// `key`_min and `key`_max: lo <= min <= max <= hi.
void CheckCount(const std::string& key, int min_value, int max_value, int lo, int hi) {
  InRange(key + "_min", min_value, lo, hi);
  InRange(key + "_max", max_value, min_value, hi);
}

}  // namespace

void ClusterConfig::Validate() const {
  check::Vector("anchor", anchor, 100.0);
  CheckCount("fruits", fruits_min, fruits_max, 1, 40);
  RangeWithin("fruit_diameter", fruit_diameter, 0.005, 0.2);
  RangeWithin("fruit_mass", fruit_mass, 0.001, 1.0);
  InRange("fruit_irregularity", fruit_irregularity, 0.0, 0.3);
  RangeWithin("main_stem_length", main_stem_length, 0.01, 1.0);
  InRange("main_stem_diameter", main_stem_diameter, 0.0005, 0.05);
  InRange("main_stem_segments", main_stem_segments, 1, 20);
  RangeWithin("main_stem_tilt_deg", main_stem_tilt_deg, 0.0, 85.0);
  RangeWithin("azimuth_deg", azimuth_deg, -360.0, 360.0);
  CheckCount("primary_stalks", primary_stalks_min, primary_stalks_max, 1, 8);
  if (fruits_max < primary_stalks_min) {
    throw ConfigError("fruits_max", "must be at least cluster.primary_stalks_min");
  }
  RangeWithin("stalk_length", stalk_length, 0.005, 0.5);
  InRange("stalk_diameter", stalk_diameter, 0.0003, main_stem_diameter);
  InRange("stalk_segments", stalk_segments, 1, 10);
  RangeWithin("stalk_spread_deg", stalk_spread_deg, 0.0, 85.0);
  RangeWithin("pedicel_length", pedicel_length, 0.002, 0.1);
  InRange("pedicel_diameter", pedicel_diameter, 0.0002, stalk_diameter);
  CheckCount("rachis_forks", rachis_forks_min, rachis_forks_max, 0, 4);
  RangeWithin("rachis_length", rachis_length, 0.01, 0.3);
  Positive("joint_stiffness", joint_stiffness, 1e3);
  InRange("joint_damping", joint_damping, 0.0, 10.0);
  InRange("wood_density", wood_density, 100.0, 3000.0);
  InRange("picking_offset", picking_offset, 0.0, main_stem_length.min);
  CheckCount("leaves", leaves_min, leaves_max, 0, 20);
  RangeWithin("leaf_length", leaf_length, 0.01, 0.5);
  check::Color("fruit_color", fruit_color);
  InRange("half_mature_fraction", half_mature_fraction, 0.0, 1.0);
  check::Color("half_mature_color", half_mature_color);
  check::Color("stem_color", stem_color);
  check::Color("leaf_color", leaf_color);
  check::Color("branch_color", branch_color);
  InRange("color_variation", color_variation, 0.0, 0.5);
}

double ClusterConfig::Reach() const {
  const double rachis = rachis_forks_max > 0 ? rachis_length.max : 0.0;
  return main_stem_length.max + rachis + stalk_length.max + pedicel_length.max + fruit_diameter.max;
}

double ClusterConfig::PickingPointReach() const { return main_stem_length.max; }

void SettleConfig::Validate() const {
  Positive("max_time", max_time, 600.0);
  Positive("kinetic_energy", kinetic_energy, 1.0);
  InRange("hold_time", hold_time, 0.0, max_time);
  InRange("wind_force", wind_force, 0.0, 10.0);
  Positive("wind_time", wind_time, 100.0);
  InRange("wind_until", wind_until, 0.0, max_time);
  InRange("damping", damping, 0.0, 0.999);
  InRange("solver_iterations", solver_iterations, 1, 1000);
  InRange("coarse_iterations", coarse_iterations, 0, solver_iterations);
  InRange("breeze_iterations", breeze_iterations, 1, 1000);
  InRange("refine_energy", refine_energy, kinetic_energy, 1.0);
}

void ClusterWorldConfig::Validate() const {
  ValidateSection("physics", physics);
  ValidateSection("cluster", cluster);
  ValidateSection("settle", settle);
}

}  // namespace silbench::sim
