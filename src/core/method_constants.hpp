// Internal: the numbers of the method that the reference path and the kernels share
// (docs/method.md). The kernels receive them as build options (-D..., see
// kernel_constant_options in src/opencl), so each is defined here only.
#pragma once

namespace pointjet::detail {

// §2: sigma_n below this fraction of s_d is not noise but the jets' own misfit on clean
// data (rounding, third-order terms): the robust weights and the quality use this floor
// rather than measure the misfit in units of itself. A last resort: the pipeline floors
// sigma_n at 1e-2 s_d before (on clean samples a torus's mean quality is 0.54 with
// sigma_n = its measured misfit, 0.998 with 1e-2 s_d). Noisy data (sigma_n >= 0.05 s_d)
// never reaches either floor.
constexpr double kSigmaFloor = 1e-3;
// §3 side selection: half-neighbourhoods cut by lines through p_i in this many tangent
// directions (2 halves each), IRLS rounds that polish the chosen plane, and the share of
// the neighbourhood's weight the chosen plane must support.
constexpr int kSplitDirections = 4;
constexpr int kPlaneIterations = 3;
constexpr double kMinPlaneSupport = 0.5;
// §4: q = exp(-max(0, E - 1) / tau), E the residual energy in units of the noise. tau
// from a sweep on the noisy cube (k = 25, 0.5 s_d): crease/face mean quality 0.29 / 0.39
// / 0.51 for tau = 0.1 / 0.25 / 0.5; 0.25 keeps faces near 0.77.
constexpr double kQualityTau = 0.25;
// §2, the noise sample's k-NN selection term: the energy sees 1 - kSelection (s / r_i)^2
// of the noise variance, at least 1 - kMaxUnseen of it (measured on a sphere: the median
// then reads the noise within 0.3% from 0.1 to 0.5 s_d, k = 25 to 60).
constexpr double kSelection = 2.9;
constexpr double kMaxUnseen = 0.5;
// §3, "Scale": the share of a jet's wider row in its fit falls linearly from 1 to 0 as the
// plain quadric of that row leaves a residual variance (energy / dof) from kScaleFitLow to
// kScaleFitHigh sigma_n^2. docs/sweep.md, "Per-point scale": hard thresholds of 1.25, 1.5
// and 2 compared on the 0.2 s_d cases; the ramp keeps 1.5 as its middle.
constexpr double kScaleFitLow = 1.25;
constexpr double kScaleFitHigh = 1.75;
// §9, the further rounds' two families: the bent family's share goes from 0 to 1 as the
// flat family's disagreement exceeds the bent one's by -kFamilyRamp to +kFamilyRamp of
// their sum (1/2 where they agree as well). A ramp, not a choice: a hard choice flips on
// rounding, and the rounds and the point filter then carry the flip to the neighbours.
constexpr double kFamilyRamp = 0.25;
// The bent family's share from the disagreements 1 - |sum w m| / sum w of both families.
inline double bent_share(double flat, double bent) {
  const double total = flat + bent;
  if (!(total > 0)) return 0.0;
  const double s = 0.5 + (flat - bent) / (2 * kFamilyRamp * total);
  return s <= 0 ? 0.0 : (s >= 1 ? 1.0 : s);
}
// The share t of the wider row at a residual variance of `ratio` sigma_n^2.
inline double wide_share(double ratio) {
  const double t = (kScaleFitHigh - ratio) / (kScaleFitHigh - kScaleFitLow);
  return t <= 0 ? 0.0 : (t >= 1 ? 1.0 : t);
}

}  // namespace pointjet::detail
