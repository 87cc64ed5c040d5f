// Internal: real roots of a small polynomial, for closest points on curved shapes.
#pragma once
#include <vector>

namespace pointjet::detail {

// Real roots of sum_i c[i] x^i (c[0] first). Leading zero coefficients are dropped.
// Roots come from the companion matrix, then are polished by Newton's method on the
// polynomial itself. Near-real pairs (double roots perturbed by rounding) are kept as
// real: callers use the roots as candidates and measure each one directly.
std::vector<double> real_polynomial_roots(std::vector<double> c);

// Product of two polynomials in the same coefficient order.
std::vector<double> polynomial_multiply(const std::vector<double>& a, const std::vector<double>& b);

}  // namespace pointjet::detail
