#include "nbv/core/config.hpp"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace nbv::config {

std::string num(double v) {
  // A stream's default 6 significant digits, or more when 6 do not read back to v (6 made 0.1000004 and
  // 0.1 print alike in the messages that told them apart).
  std::string text;
  for (int digits = 6; digits <= 17; ++digits) {
    std::ostringstream s;
    s.precision(digits);
    s << v;
    text = s.str();
    if (!std::isfinite(v) || std::strtod(text.c_str(), nullptr) == v) break;
  }
  return text;
}

Check Check::above(double lo) {
  Check c;
  c.kind_ = Kind::Range;
  c.lo_ = lo;
  c.has_lo_ = c.lo_open_ = true;
  return c;
}

Check Check::atLeast(double lo) {
  Check c = above(lo);
  c.lo_open_ = false;
  return c;
}

Check Check::atMost(double hi) {
  Check c;
  c.kind_ = Kind::Range;
  c.hi_ = hi;
  c.has_hi_ = true;
  return c;
}

Check Check::range(double lo, double hi, bool lo_open, bool hi_open) {
  Check c;
  c.kind_ = Kind::Range;
  c.lo_ = lo;
  c.hi_ = hi;
  c.has_lo_ = c.has_hi_ = true;
  c.lo_open_ = lo_open;
  c.hi_open_ = hi_open;
  return c;
}

Check Check::oneOf(std::vector<std::string> allowed) {
  Check c;
  c.kind_ = Kind::OneOf;
  c.allowed_ = std::move(allowed);
  return c;
}

Check Check::nonZero() {
  Check c;
  c.kind_ = Kind::NonZero;
  return c;
}

Check Check::finite() const {
  Check c = *this;
  c.finite_ = true;
  return c;
}

std::string Check::describe() const {
  std::string rule;
  switch (kind_) {
    case Kind::Any: break;
    case Kind::NonZero: return "not zero";
    case Kind::OneOf:
      for (const auto& a : allowed_) rule += (rule.empty() ? "one of " : ", ") + a;
      return rule;
    case Kind::Range:
      if (has_lo_ && has_hi_)
        rule = "in " + std::string(lo_open_ ? "(" : "[") + num(lo_) + ", " + num(hi_) + (hi_open_ ? ")" : "]");
      else if (has_lo_)
        rule = std::string(lo_open_ ? "> " : ">= ") + num(lo_);
      else if (has_hi_)
        rule = "at most " + num(hi_);
      break;
  }
  if (finite_) rule = rule.empty() ? "finite" : rule + " and finite";
  return rule;
}

std::string Check::operator()(double v) const {
  if (kind_ != Kind::Range && !finite_) return {};
  const bool lo_ok = !has_lo_ || (lo_open_ ? v > lo_ : v >= lo_);
  const bool hi_ok = !has_hi_ || (hi_open_ ? v < hi_ : v <= hi_);
  const bool finite_ok = !finite_ || std::isfinite(v);
  if (lo_ok && hi_ok && finite_ok) return {};
  return "must be " + describe() + ", got " + num(v);
}

std::string Check::operator()(const std::string& v) const {
  if (kind_ != Kind::OneOf) return {};
  for (const auto& a : allowed_)
    if (a == v) return {};
  return "must be " + describe() + ", got '" + v + "'";
}

std::string Check::operator()(const Vec3& v) const {
  if (kind_ == Kind::NonZero && !(v.norm() > 1e-9)) return "must not be zero";
  if (kind_ == Kind::Range) {
    for (int i = 0; i < 3; ++i) {
      const std::string m = (*this)(v[i]);
      if (!m.empty()) return "element " + std::to_string(i) + " " + m;
    }
  }
  return {};
}

}  // namespace nbv::config
