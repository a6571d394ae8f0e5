// Fuzz target: arm file text -> loadPhantomOmniArmFile (parse and validate). The text is written
// to a file per input, because the loader reads paths. Properties: a refused file throws
// ConfigError and the message starts with the file's path; an accepted one has the ranges the
// loader promises (positive lengths, masses and limits, min < max on the elbow range).

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "coop/core/scenario/arm_file.hpp"
#include "coop/core/scenario/yaml_reader.hpp"
#include "fuzz_support.hpp"

namespace {

void checkAccepted(const coop::PhantomOmniArmFile& arm) {
  const coop::PhantomOmniParameters& p = arm.parameters;
  const bool positive = p.l1_m > 0.0 && p.l2_m > 0.0 && p.mass_a_kg > 0.0 && p.mass_c_kg > 0.0 &&
                        p.mass_be_kg > 0.0 && p.mass_df_kg > 0.0 &&
                        arm.plant_model_error_scale > 0.0 && p.min_jacobian_determinant_m3 > 0.0 &&
                        (arm.torque_limits.max_abs_n_m.array() > 0.0).all();
  const bool finite = std::isfinite(p.l3_m) && std::isfinite(p.l5_m) && std::isfinite(p.l6_m) &&
                      std::isfinite(p.gravity_m_s2) && arm.friction.coulomb_n_m.allFinite() &&
                      arm.friction.viscous_n_m_s_rad.allFinite() &&
                      std::isfinite(arm.elbow_relative_min_rad) &&
                      std::isfinite(arm.elbow_relative_max_rad);
  if (!positive || !finite || !(arm.elbow_relative_min_rad < arm.elbow_relative_max_rad)) {
    coop::fuzz::finding("an accepted arm file with a value outside the loader's own ranges");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const coop::fuzz::ScratchDirectory dir;
  const std::string path = (dir.path() / "arm.yaml").string();
  coop::fuzz::writeFile(path, data, size);
  try {
    checkAccepted(coop::loadPhantomOmniArmFile(path));
  } catch (const coop::ConfigError& e) {
    coop::fuzz::requireNamesFile(e.what(), path);
  }
  return 0;
}
