// Active force-length curves fL(l~) of the muscle classes the reader knows,
// with OpenSim's formulas and default parameters. l~ = fibre length / l0.
#pragma once
#include <array>
#include <memory>
#include <string>
#include <vector>

#include <trunkfes/model/functions.hpp>

namespace trunkfes {

class ActiveForceLengthCurve {
 public:
  virtual ~ActiveForceLengthCurve() = default;
  virtual double value(double norm_fiber_length) const = 0;
  virtual std::string describe() const = 0;
};
using ActiveForceLengthCurvePtr = std::shared_ptr<const ActiveForceLengthCurve>;

// Thelen (2003): exp(-(l~ - 1)^2 / KshapeActive), KshapeActive default 0.45.
class ThelenActiveForceLength final : public ActiveForceLengthCurve {
 public:
  explicit ThelenActiveForceLength(double kshape_active = 0.45) : k_(kshape_active) {}
  double value(double l) const override;
  std::string describe() const override;
  double kshape_active() const { return k_; }

 private:
  double k_;
};

// De Groote et al. (2016): sum of three Gaussian-like terms, width scalable.
class DeGrooteFreglyActiveForceLength final : public ActiveForceLengthCurve {
 public:
  explicit DeGrooteFreglyActiveForceLength(double width_scale = 1.0) : scale_(width_scale) {}
  double value(double l) const override;
  std::string describe() const override;
  double width_scale() const { return scale_; }

 private:
  double scale_;
};

// Millard et al. (2013) ActiveForceLengthCurve: five C2-continuous quintic
// Bezier "corner" segments (SmoothSegmentedFunction), constant minimum_value
// outside [min_norm_active_fiber_length, max_norm_active_fiber_length].
struct MillardActiveForceLengthParameters {
  double min_norm_active_fiber_length = 0.47 - 0.0259;
  double transition_norm_fiber_length = 0.6259;
  double max_norm_active_fiber_length = 1.8123;
  double shallow_ascending_slope = 0.8616;
  double minimum_value = 0.1;
};

class MillardActiveForceLength final : public ActiveForceLengthCurve {
 public:
  explicit MillardActiveForceLength(const MillardActiveForceLengthParameters& p = {});
  double value(double l) const override;
  std::string describe() const override;
  const MillardActiveForceLengthParameters& parameters() const { return p_; }
  // Abscissae where the Bezier corners join (6 values, first and last are the domain ends).
  std::vector<double> joins() const;

 private:
  struct Segment {
    std::array<double, 6> x, y;
  };
  MillardActiveForceLengthParameters p_;
  std::vector<Segment> segments_;
};

// A curve given as an OpenSim Function of l~ (Delp1990Muscle_Deprecated,
// Schutte1993Muscle_Deprecated, RigidTendonMuscle: usually a SimmSpline).
class FunctionActiveForceLength final : public ActiveForceLengthCurve {
 public:
  explicit FunctionActiveForceLength(FunctionPtr f, std::string label) : f_(std::move(f)), label_(std::move(label)) {}
  double value(double l) const override { return f_->value(l); }
  std::string describe() const override { return label_; }
  const FunctionPtr& function() const { return f_; }

 private:
  FunctionPtr f_;
  std::string label_;
};

// The generic active force-length curve of the Delp (1990) / SIMM model
// (the points every Delp-derived OpenSim model carries), as a SimmSpline.
FunctionPtr delp_generic_active_force_length_function();

}  // namespace trunkfes
