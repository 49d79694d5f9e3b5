// Values with a bound on their rounding error: what lets the analyzer tell a real difference
// from floating-point noise by the computation's own error, not by a fixed tolerance.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

namespace rewardc::analyzer {

// |value - exact| <= error, where exact is the expression evaluated in real arithmetic on the
// same double inputs (constants as the doubles they were read as), along the branches the
// double computation took. error is 0 when every operation was exact, and +infinity when no
// bound is known (an overflow, a divisor within its own bound of zero).
struct Bounded {
  double value = 0;
  double error = 0;
};

namespace rounding {

inline constexpr double infinity = std::numeric_limits<double>::infinity();

// Bounds are themselves computed in floating point; widening each one by a few units in the
// last place keeps it an upper bound through the few operations that produce it.
inline double widen(double bound) {
  return bound == 0 ? 0 : bound * (1 + 0x1p-50);
}

// The exact rounding error of s = a + b (Knuth's TwoSum): a + b == s + error exactly.
inline double sum_error(double a, double b, double s) {
  const double bb = s - a;
  return (a - (s - bb)) + (b - bb);
}

// The exact rounding error a * b - p of p = a * b (Dekker's product, by Veltkamp's split),
// signed; NaN where the split could overflow or the error underflow.
inline double exact_product_error(double a, double b, double p) {
  if (p == 0 && (a == 0 || b == 0)) {
    return 0;
  }
  if (!(std::fabs(a) < 0x1p995 && std::fabs(b) < 0x1p995 && std::fabs(p) > 0x1p-960)) {
    return std::numeric_limits<double>::quiet_NaN();
  }
#ifdef FP_FAST_FMA
  // Where a fused multiply-add is fast the compiler may contract the split's products into
  // one, which would break it; the fused operation gives the error exactly.
  return std::fma(a, b, -p);
#else
  constexpr double splitter = 0x1p27 + 1;
  const double ca = splitter * a;
  const double ah = ca - (ca - a);
  const double al = a - ah;
  const double cb = splitter * b;
  const double bh = cb - (cb - b);
  const double bl = b - bh;
  return ((ah * bh - p) + ah * bl + al * bh) + al * bl;
#endif
}

// |a * b - p|: exact where it can be computed, else half an ulp of p (and the smallest
// subnormal, for an underflow).
inline double product_error(double a, double b, double p) {
  const double e = exact_product_error(a, b, p);
  return std::isnan(e) ? std::fabs(p) * 0x1p-53 + 0x1p-1074 : std::fabs(e);
}

inline Bounded add(Bounded a, Bounded b) {
  const double s = a.value + b.value;
  if (!std::isfinite(s)) {
    return {s, infinity};
  }
  return {s, widen(a.error + b.error + std::fabs(sum_error(a.value, b.value, s)))};
}

inline Bounded negate(Bounded a) {
  return {-a.value, a.error};
}

inline Bounded subtract(Bounded a, Bounded b) {
  return add(a, negate(b));
}

// Whether x is an integer of at most 26 bits: the product of two such is exact, the common
// case (sensor values, counts, integer constants), which skips the exact error's 17 flops.
inline bool small_integer(double x) {
  return std::fabs(x) < 0x1p26 && static_cast<double>(static_cast<std::int32_t>(x)) == x;
}

inline Bounded multiply(Bounded a, Bounded b) {
  const double p = a.value * b.value;
  if (a.error == 0 && b.error == 0 && small_integer(a.value) && small_integer(b.value)) {
    return {p, 0};
  }
  if (!std::isfinite(p)) {
    return {p, infinity};
  }
  // |AB - ab| <= |a| eb + |b| ea + ea eb for |A - a| <= ea, |B - b| <= eb.
  const double propagated =
      std::fabs(a.value) * b.error + std::fabs(b.value) * a.error + a.error * b.error;
  return {p, widen(propagated + product_error(a.value, b.value, p))};
}

inline Bounded divide(Bounded a, Bounded b) {
  const double q = a.value / b.value;
  if (!std::isfinite(q) || !(std::fabs(b.value) > b.error)) {
    return {q, infinity};
  }
  // The quotient's own error: the remainder a - q b is exact (it is a rounding error), so
  // |a / b - q| = |a - q b| / |b|, with q b computed exactly as qb plus its error.
  const double qb = q * b.value;
  if (a.error == 0 && b.error == 0 && small_integer(q) && small_integer(b.value) && qb == a.value) {
    return {q, 0};  // an integer quotient whose product with b is exact and gives a back
  }
  const double e = exact_product_error(q, b.value, qb);
  double local = 0;
  if (std::isnan(e)) {
    local = std::fabs(q) * 0x1p-53 + 0x1p-1074;
  } else if (const double remainder = std::fabs((a.value - qb) - e); remainder != 0) {
    local = widen(remainder / std::fabs(b.value)) + 0x1p-1074;
  }
  // |A/B - a/b| <= (|a - A| + |a/b| |b - B|) / (|b| - eb).
  const double propagated =
      a.error + b.error == 0 ? 0
                             : (a.error + std::fabs(q) * b.error) / (std::fabs(b.value) - b.error);
  return {q, widen(propagated + local)};
}

// Whether a computed difference counts as zero: within its bound, and that bound known. The
// analyzer takes such a difference as none, so it is a claim up to that bound (0: exactly).
inline bool zero_within_bound(Bounded d) {
  return std::isfinite(d.error) && std::fabs(d.value) <= d.error;
}

// f11 - f01 - f10 + f00 with its bound: the mixed second difference that is zero at every
// point exactly when two slots do not interact.
inline Bounded mixed_difference(Bounded f11, Bounded f01, Bounded f10, Bounded f00) {
  return add(subtract(subtract(f11, f01), f10), f00);
}

}  // namespace rounding
}  // namespace rewardc::analyzer
