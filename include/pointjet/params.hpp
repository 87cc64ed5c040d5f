// Parameters shared by the stages. One struct per concept, documented defaults.
// The CLI builds its options from these structs rather than repeating the numbers.
#pragma once
#include <pointjet/progress.hpp>

namespace pointjet {

// `paper`: SPEC sections 0-7 read literally. `robust` (default): SPEC section 10.
enum class Profile { Paper, Robust };

const char* to_string(Profile p);
Profile profile_from_string(const char* s);  // "paper" | "robust"; throws InputError

// Neighbourhoods (SPEC 0).
struct NeighborParams {
  int k = 25;  // neighbourhood size, the point itself included; k >= 3
};

// Jet estimation (SPEC 1, R2-R4).
struct JetParams {
  Profile profile = Profile::Robust;
  int frame_iterations = 4;  // steps 3-4 of SPEC 1, in all
  double robust_c = 2.5;     // R3: Welsch constant c_r, residual weight exp(-(r/(c_r sigma_n))^2)
};

// How to run: threads (0 = all cores) and the progress callback.
struct RunOptions {
  int threads = 0;
  ProgressCallback progress;
};

}  // namespace pointjet
