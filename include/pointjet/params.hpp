// Parameters shared by the stages. One struct per concept, documented defaults.
// The CLI builds its options from these structs rather than repeating the numbers.
#pragma once
#include <pointjet/progress.hpp>

namespace pointjet {

// `paper`: the 2004 paper's method read literally; `robust` (default): docs/method.md §14.
enum class Profile { Paper, Robust };

const char* to_string(Profile p);
Profile profile_from_string(const char* s);  // "paper" | "robust"; throws InputError

// Neighbourhoods (§1).
struct NeighborParams {
  int k = 25;  // neighbourhood size, the point itself included; k >= 3
  // Robust profile: each neighbourhood keeps to its point's own sheet (§1, "Sheets"). Where
  // the offsets of a point's 2k nearest candidates from their local plane split into two
  // groups at least this many pooled standard deviations apart (a thin wall, the far face
  // of a crease), the k nearest of its own group form the neighbourhood. <= 0: the plain
  // k nearest (the paper profile always uses those).
  double sheet_separation = 3.0;
  // Robust profile: per-point scale of the jets (§3, "Scale"). Each row holds
  // round(jet_scale x k) neighbours; a point's jet fits all of them where a plain quadric
  // explains them within the noise, its k nearest where the misfit shows, and a share of
  // the rest between. The filters and the noise level always read the k nearest. 1: every
  // jet fits k (the paper profile always does).
  double jet_scale = 1.4;
  // Robust profile with adaptive filters, `denoise` (a raw scan): a scan whose curvature
  // changes between neighbours faster than its noise explains (fine detail, or a sparse
  // scan) is filtered with smaller neighbourhoods, down to k / 2 (§12, "k shrinks with
  // fine detail"). false: k as given.
  bool adapt_to_detail = true;
  // Robust profile with adaptive filters, `denoise`: where the residuals of the result (its
  // input's offsets along the normals) are more coherent than white noise, the filter
  // followed a shape its neighbourhoods are too large for, and `denoise` runs again with a
  // smaller k, down to k / 2 (§12, "k shrinks until the residuals are white"); where they
  // are white and stay as white at 1.4 k, it keeps the larger k, at most twice (§12, "k
  // grows while the residuals stay white"). false: k as the rules above chose it.
  bool adapt_to_residuals = true;
};

// Jet estimation (§3, §4).
struct JetParams {
  Profile profile = Profile::Robust;
  int frame_iterations = 4;  // §3: fit + frame refinement rounds, in all
  double robust_c = 2.5;     // §3: Welsch constant c_r, residual weight exp(-(r/(c_r sigma_n))^2)
  // Robust profile: the side selection and the Welsch weights (§3). false: the Gaussian
  // weights alone, with the robust quality (§4): the plain output jets of §10 step 7.
  bool robust_weights = true;
};

// How to run: threads of the CPU work (0 = all cores) and the progress callback, which can
// also cancel (return false: the call throws Cancelled). One struct for every call that
// takes them: the stage functions, the presets, BackendOptions::run.
struct RunOptions {
  int threads = 0;
  ProgressCallback progress;
};

}  // namespace pointjet
