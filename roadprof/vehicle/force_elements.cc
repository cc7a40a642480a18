#include "roadprof/vehicle/force_elements.h"

#include <cmath>
#include <limits>

#include "roadprof/common/error.h"

namespace roadprof::vehicle {

PiecewiseLinearCurve::PiecewiseLinearCurve(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)) {
  // The vehicle reader's ValidateCurve (params.cc) has refused other curves.
  ROADPROF_CHECK(x_.size() >= 2 && x_.size() == y_.size(),
                 "a curve needs at least two points, as many forces as positions");
  slope_.resize(x_.size() - 1);
  for (std::size_t i = 0; i + 1 < x_.size(); ++i)
    slope_[i] = (y_[i + 1] - y_[i]) / (x_[i + 1] - x_[i]);
  offset_.resize(slope_.size());
  line_slope_ = slope_;
  for (std::size_t i = 0; i < slope_.size(); ++i) offset_[i] = y_[i] - slope_[i] * x_[i];
  const int interior = static_cast<int>(x_.size()) - 2;
  inline_ = interior <= kInline;
  knots_.fill(std::numeric_limits<double>::infinity());
  if (inline_)
    for (int j = 1; j <= interior; ++j) knots_[j] = x_[j];
  primitive_.assign(x_.size(), 0.0);
  for (std::size_t i = 1; i < x_.size(); ++i)
    primitive_[i] = primitive_[i - 1] + 0.5 * (y_[i] + y_[i - 1]) * (x_[i] - x_[i - 1]);
}

double PiecewiseLinearCurve::Primitive(double x) const {
  const int i = Segment(x);
  const double dx = x - x_[i];
  return primitive_[i] + y_[i] * dx + 0.5 * slope_[i] * dx * dx;
}

double PiecewiseLinearCurve::Inverse(double y) const {
  const int n = static_cast<int>(y_.size());
  int i = 0;
  while (i < n - 2 && y >= y_[i + 1]) ++i;
  return x_[i] + (y - y_[i]) / slope_[i];
}

}  // namespace roadprof::vehicle
