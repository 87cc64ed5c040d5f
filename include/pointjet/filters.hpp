// The bilateral filters with jet predictors (SPEC 3-4, R5-R7), reference path.
// OWNER: filters/pipeline work (issue 3). Others read it; extend it there.
#pragma once
#include <pointjet/jets.hpp>
#include <pointjet/params.hpp>

namespace pointjet {

enum class NormalFilter { Noisy, LessNoisy };     // SPEC 4: influence 1-|n.n'| / distance
enum class PointFilter { Drifting, NonDrifting };  // SPEC 4: vertical projection / ray

// Widths and switches of the filters. Defaults are the documented sweep results.
struct FilterParams {
  Profile profile = Profile::Robust;
  double sigma_f = 1.0;              // spatial width (paper: k sigma_f s_d^2; robust: sigma_f r_i)
  double sigma_g_curvature = 1.0;    // paper influence widths, one per filter
  double sigma_g_normal = 1.0;
  double sigma_g_point = 1.0;
  double sigma_theta_deg = 15.0;     // robust normal range width, degrees
  double sigma_position = 4.0;       // robust position range width, in sigma_n
  double sigma_curvature = 1.0;      // robust curvature range width, in median ||dGamma||
  int normal_iterations = 20;        // R7
  bool use_quality = true;           // q_j in W_ij
  bool filter_curvature = true;      // stage 3 on/off
};

// Cloud-wide scales of one pass.
struct PassScales {
  int k = 25;
  double sd = 0;        // sampling distance
  double sigma_n = 0;   // noise level (robust)
  double s0 = 0;        // shock formation control (SPEC 6), 0 = off
};

}  // namespace pointjet
