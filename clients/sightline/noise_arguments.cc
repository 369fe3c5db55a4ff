#include "clients/sightline/noise_arguments.h"

#include "clients/sightline/validators.h"

namespace sightline::cli {

void AddNoiseArguments(CLI::App& command, NoiseArguments& arguments, const std::string& otherwise) {
  // The server checks the ranges and names the field.
  command
      .add_option("--position-noise", arguments.position_m,
                  "the detector's position error, metres (standard deviation of each "
                  "coordinate; default: " +
                      otherwise + ")")
      ->type_name("METRES")
      ->check(NonNegative());
  command
      .add_option("--angle-noise", arguments.angle_deg,
                  "the detector's orientation error, degrees (standard deviation of the "
                  "rotation angle; default: " +
                      otherwise + ")")
      ->type_name("DEG")
      ->check(NonNegative());
}

std::optional<v1::DetectorNoise> DeclaredNoise(const NoiseArguments& arguments) {
  if (!arguments.position_m.has_value() && !arguments.angle_deg.has_value()) return std::nullopt;
  v1::DetectorNoise noise;
  if (arguments.position_m.has_value()) noise.set_position_m(*arguments.position_m);
  if (arguments.angle_deg.has_value()) noise.set_angle_deg(*arguments.angle_deg);
  return noise;
}

}  // namespace sightline::cli
