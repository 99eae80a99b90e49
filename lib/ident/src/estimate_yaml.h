// One estimated parameter as fhc-fit's files write it (plant.yaml's robots.robotN.parameters,
// arm.yaml's parameters and load_events): value, σ and unit, in that order; the file adds
// its own flags (fixed or identified, at_bound, prior, truth) after them.
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string>
#include <string_view>

namespace fhc::ident::detail {

/// `sigma` where the fit has one; without it the word saying why (`no_sigma`: "fixed at
/// prior", "unavailable"), never a number a reader could take for a confident estimate.
inline YAML::Node EstimateNode(double value, std::optional<double> sigma, std::string_view no_sigma,
                               std::string_view unit) {
  YAML::Node n;
  n["value"] = value;
  if (sigma) {
    n["sigma"] = *sigma;
  } else {
    n["sigma"] = std::string(no_sigma);
  }
  n["unit"] = std::string(unit);
  return n;
}

}  // namespace fhc::ident::detail
