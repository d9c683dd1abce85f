// Muscle strength profiles: which maximum isometric forces (and, where a fit moved them, tendon
// slack lengths) a study's model carries. The built-in model file holds the reference study's own
// values (Lambrecht et al. 2009, Table 1, after its tuning); another profile is a scale per
// segment group applied to the loaded model, never written into the model file.
#pragma once
#include <span>
#include <string>
#include <vector>

#include <trunkfes/model/error.hpp>

namespace trunkfes {

enum class StrengthProfile {
  Seed,        // the model file's own values (the built-in model: Table 1 as printed)
  Literature,  // fits to young adults' strength (Anderson 2007, Chaffin 1999, Kocjan & Sarabon 2014)
};
inline constexpr const char* kStrengthProfileNames[2] = {"seed", "literature"};
// By its study-file name; InputError listing the names otherwise.
StrengthProfile strength_profile_by_name(const std::string& name);

// One segment group's change: Fmax x force_scale, tendon slack length + tendon_slack_change (m;
// + shortens the fibres at every pose), and the published data the fit was made against.
struct SegmentStrengthChange {
  std::vector<std::string> segments;
  double force_scale = 1.0;
  double tendon_slack_change_m = 0.0;
  const char* fitted_to = "";
};

// The changes a profile makes (empty for Seed). Literature: one fit per muscle group on the
// built-in model's paths, hip groups over hip flexion 56-85 deg against Anderson, Madigan &
// Nussbaum 2007 (young men), back extensors against Chaffin et al. 1999, abdominals against the
// extension/flexion ratio in sitting of Kocjan & Sarabon 2014 (models/seated_trunk_hip.md).
std::span<const SegmentStrengthChange> strength_profile_changes(StrengthProfile profile);

}  // namespace trunkfes
