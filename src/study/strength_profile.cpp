#include <trunkfes/study/strength_profile.hpp>

namespace trunkfes {

StrengthProfile strength_profile_by_name(const std::string& name) {
  for (int k = 0; k < 2; ++k)
    if (name == kStrengthProfileNames[k]) return static_cast<StrengthProfile>(k);
  throw InputError("unknown strength profile '" + name + "' (expected \"seed\" or \"literature\")");
}

std::span<const SegmentStrengthChange> strength_profile_changes(StrengthProfile profile) {
  // Specific tensions the fits found (N/cm^2) over the reference study's: hip extensors 57.5 over
  // 32, hip flexors 51.5 over 50, back extensors 72.0 over 57.6, abdominals 30.0 over 22.
  static const SegmentStrengthChange kLiterature[] = {
      {{"G1", "G2", "G3"}, 57.5 / 32.0, 0.0275, "hip extension moment against hip flexion 56-85 deg (Anderson et al. 2007)"},
      {{"AM", "SM", "ST", "BF"}, 57.5 / 32.0, 0.0, "hip extension moment magnitude (Anderson et al. 2007)"},
      {{"IL", "PM"}, 51.5 / 50.0, -0.015, "hip flexion moment against hip flexion 56-85 deg (Anderson et al. 2007)"},
      {{"ES", "LD1", "LD2", "QL"}, 72.0 / 57.6, 0.0, "lumbar extension moment at 20-60 deg (Chaffin et al. 1999)"},
      {{"RA", "EO", "IO"}, 30.0 / 22.0, 0.0, "extension/flexion moment ratio in sitting (Kocjan & Sarabon 2014)"},
  };
  if (profile == StrengthProfile::Literature) return kLiterature;
  return {};
}

}  // namespace trunkfes
