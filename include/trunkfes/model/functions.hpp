// Scalar functions of one coordinate, as OpenSim defines them (Constant,
// LinearFunction, SimmSpline, NaturalCubicSpline, PiecewiseLinearFunction,
// PolynomialFunction, MultiplierFunction, Sine). Immutable after construction.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include <trunkfes/model/error.hpp>

namespace trunkfes {

class Function {
 public:
  virtual ~Function() = default;
  virtual double value(double x) const = 0;
  virtual double derivative(double x) const = 0;
  // OpenSim element name, for messages and for writing models back out.
  virtual std::string type_name() const = 0;
};

using FunctionPtr = std::shared_ptr<const Function>;

class ConstantFunction final : public Function {
 public:
  explicit ConstantFunction(double v) : v_(v) {}
  double value(double) const override { return v_; }
  double derivative(double) const override { return 0.0; }
  std::string type_name() const override { return "Constant"; }
  double constant() const { return v_; }

 private:
  double v_;
};

// y = slope * x + intercept (OpenSim LinearFunction coefficients "slope intercept").
class LinearFunction final : public Function {
 public:
  LinearFunction(double slope, double intercept) : a_(slope), b_(intercept) {}
  double value(double x) const override { return a_ * x + b_; }
  double derivative(double) const override { return a_; }
  std::string type_name() const override { return "LinearFunction"; }
  double slope() const { return a_; }
  double intercept() const { return b_; }

 private:
  double a_, b_;
};

// Piecewise cubic y_k + dx (b_k + dx (c_k + dx d_k)) on knots x_k, linear
// extrapolation with the end slopes: the evaluation both OpenSim splines share.
class CubicSpline : public Function {
 public:
  double value(double x) const override;
  double derivative(double x) const override;
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }

 protected:
  CubicSpline(std::vector<double> x, std::vector<double> y, const char* what);
  std::vector<double> x_, y_, b_, c_, d_;
};

// OpenSim's SimmSpline: the cubic spline of Forsythe, Malcolm & Moler
// (end conditions: third derivatives at the ends match those of the cubics
// through the first and last four points). Two points give a straight line.
class SimmSpline final : public CubicSpline {
 public:
  SimmSpline(std::vector<double> x, std::vector<double> y);
  std::string type_name() const override { return "SimmSpline"; }
};

// Natural cubic spline (zero second derivative at the ends), OpenSim's NaturalCubicSpline.
class NaturalCubicSpline final : public CubicSpline {
 public:
  NaturalCubicSpline(std::vector<double> x, std::vector<double> y);
  std::string type_name() const override { return "NaturalCubicSpline"; }
};

// Piecewise linear interpolation, linear extrapolation of the end segments.
class PiecewiseLinearFunction final : public Function {
 public:
  PiecewiseLinearFunction(std::vector<double> x, std::vector<double> y);
  double value(double x) const override;
  double derivative(double x) const override;
  std::string type_name() const override { return "PiecewiseLinearFunction"; }
  const std::vector<double>& x() const { return x_; }
  const std::vector<double>& y() const { return y_; }

 private:
  std::size_t segment(double x) const;
  std::vector<double> x_, y_;
};

// Coefficients from the highest power to the constant term (OpenSim order).
class PolynomialFunction final : public Function {
 public:
  explicit PolynomialFunction(std::vector<double> coefficients) : c_(std::move(coefficients)) {}
  double value(double x) const override;
  double derivative(double x) const override;
  std::string type_name() const override { return "PolynomialFunction"; }
  const std::vector<double>& coefficients() const { return c_; }

 private:
  std::vector<double> c_;
};

// scale * f(x)
class MultiplierFunction final : public Function {
 public:
  MultiplierFunction(FunctionPtr f, double scale) : f_(std::move(f)), scale_(scale) {}
  double value(double x) const override { return scale_ * f_->value(x); }
  double derivative(double x) const override { return scale_ * f_->derivative(x); }
  std::string type_name() const override { return "MultiplierFunction"; }
  const FunctionPtr& inner() const { return f_; }
  double scale() const { return scale_; }

 private:
  FunctionPtr f_;
  double scale_;
};

// amplitude * sin(omega * x + phase) + offset
class SineFunction final : public Function {
 public:
  SineFunction(double amplitude, double omega, double phase, double offset)
      : A_(amplitude), w_(omega), phi_(phase), off_(offset) {}
  double value(double x) const override;
  double derivative(double x) const override;
  std::string type_name() const override { return "Sine"; }
  double amplitude() const { return A_; }
  double omega() const { return w_; }
  double phase() const { return phi_; }
  double offset() const { return off_; }

 private:
  double A_, w_, phi_, off_;
};

}  // namespace trunkfes
