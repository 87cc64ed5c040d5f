// The library in a few lines: sample a noisy box with sharp edges, denoise it, and
// measure the result against the exact box. Built by tests/package against an installed
// pointjet (find_package(pointjet)), so it also proves the package works.
#include <pointjet/eval.hpp>
#include <pointjet/pointjet.hpp>

#include <cstdio>

int main() {
  using namespace pointjet;
  auto box = make_box(Vec3(1.0, 0.8, 0.6));
  NoisyCase input = make_sampled_case(*box, 20000, /*alpha=*/0.5, /*seed=*/1);

  Cloud cloud;
  cloud.positions = input.noisy;
  Report report = denoise(cloud);  // robust profile, OpenCL when there is a device

  Metrics before = evaluate(input.noisy, {}, *box);
  Metrics after = evaluate(cloud.positions, cloud.normals, *box);
  std::printf("backend: %s\nRMS %.3g -> %.3g s_d, normal error mean %.2f deg\n",
              report.backend.c_str(), before.rms_sd, after.rms_sd, after.normal_mean_deg);
  // A denoised box is at least twice as close to the exact surface: the package test
  // checks this exit code.
  return after.rms_sd < 0.5 * before.rms_sd ? 0 : 1;
}
