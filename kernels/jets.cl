// SPEC 1 (and R2-R4 of the robust profile): one work-item per point fits its jet.
// Port of src/reference/jets.cpp in float: local coordinates are scaled by 1/r_i before
// any system is formed (SPEC 1.3), which is what keeps float32 accurate.

// Reciprocal condition below which a fit is degenerate (SPEC 1: collinear points, fewer
// than 6 distinct points, points on one conic). The reference path asks LDLT's rcond of
// the normal equations for 1e-10; the QR below sees cond(sqrt(W) X) = sqrt(cond(A)), so
// the same limit is 1e-5 on the ratio of R's diagonal entries.
#define PJ_MIN_RDIAG_RATIO 1e-5f

// Weighted least squares by modified Gram-Schmidt QR of sqrt(W) X: float keeps
// eps * cond(X) digits instead of the normal equations' eps * cond(X)^2.
// X is PJ_K x n (column-major, overwritten by Q), b (length PJ_K) the right-hand side.
// On success x = argmin |sqrt(W) (X x - b)| and R (n x n, upper, row-major) is kept.
inline int pj_qr_lsq(float* X, float* b, int n, float* R, float* x) {
  float rmax = 0.0f;
  for (int j = 0; j < n; ++j) {
    float* aj = X + j * PJ_K;
    for (int i = 0; i < j; ++i) {
      const float* qi = X + i * PJ_K;
      float r = 0.0f;
      for (int m = 0; m < PJ_K; ++m) r += qi[m] * aj[m];
      R[i * 6 + j] = r;
      for (int m = 0; m < PJ_K; ++m) aj[m] -= r * qi[m];
    }
    float nn = 0.0f;
    for (int m = 0; m < PJ_K; ++m) nn += aj[m] * aj[m];
    const float rjj = sqrt(nn);
    rmax = fmax(rmax, rjj);
    if (!(rjj > PJ_MIN_RDIAG_RATIO * rmax)) return 0;
    R[j * 6 + j] = rjj;
    for (int m = 0; m < PJ_K; ++m) aj[m] /= rjj;
    // The right-hand side as one more column (MGS): c_j = q_j . b, b -= c_j q_j.
    float c = 0.0f;
    for (int m = 0; m < PJ_K; ++m) c += aj[m] * b[m];
    for (int m = 0; m < PJ_K; ++m) b[m] -= c * aj[m];
    x[j] = c;
  }
  for (int i = n - 1; i >= 0; --i) {  // R x = c
    float t = x[i];
    for (int k = i + 1; k < n; ++k) t -= R[i * 6 + k] * x[k];
    x[i] = t / R[i * 6 + i];
  }
  return all(isfinite(vload4(0, x))) && (n < 6 || (isfinite(x[4]) && isfinite(x[5])));
}

// The weighted design sqrt(w) X of SPEC 1.3 (full = 1: 1, x, y, x^2, xy, y^2) or SPEC 1.5
// (full = 0: 1, x^2, xy, y^2) and the weighted heights sqrt(w) z, in the frame (ex, ey, ez).
inline int pj_design(const float3* u, const float* w, float3 ex, float3 ey, float3 ez, int full,
                     float* X, float* b) {
  for (int m = 0; m < PJ_K; ++m) {
    const float x = dot(u[m], ex), y = dot(u[m], ey), z = dot(u[m], ez);
    const float s = sqrt(w[m]);
    X[0 * PJ_K + m] = s;
    if (full) {
      X[1 * PJ_K + m] = s * x;
      X[2 * PJ_K + m] = s * y;
      X[3 * PJ_K + m] = s * x * x;
      X[4 * PJ_K + m] = s * x * y;
      X[5 * PJ_K + m] = s * y * y;
    } else {
      X[1 * PJ_K + m] = s * x * x;
      X[2 * PJ_K + m] = s * x * y;
      X[3 * PJ_K + m] = s * y * y;
    }
    b[m] = s * z;
  }
  return full ? 6 : 4;
}

// Weighted least squares of z = c + a x + b y + d x^2 + e x y + f y^2 (full = 1, SPEC 1.3)
// or z = c + d x^2 + e x y + f y^2 (full = 0, SPEC 1.5) in the frame (ex, ey, ez), on the
// scaled offsets u. coef = (c, a, b, d, e, f) in scaled units (a, b = 0 when !full).
inline int pj_fit(const float3* u, const float* w, float3 ex, float3 ey, float3 ez, int full,
                  float* coef) {
  float X[6 * PJ_K], b[PJ_K], R[36], x[6];
  const int n = pj_design(u, w, ex, ey, ez, full, X, b);
  if (!pj_qr_lsq(X, b, n, R, x)) return 0;
  if (full) {
    for (int i = 0; i < 6; ++i) coef[i] = x[i];
  } else {
    coef[0] = x[0]; coef[1] = 0.0f; coef[2] = 0.0f; coef[3] = x[1]; coef[4] = x[2]; coef[5] = x[3];
  }
  return 1;
}

// Residual n_m = h(x, y) - z of one scaled offset under coef (scaled units).
inline float pj_residual(float3 u, float3 ex, float3 ey, float3 ez, const float* coef) {
  float x = dot(u, ex), y = dot(u, ey), z = dot(u, ez);
  return coef[0] + coef[1] * x + coef[2] * y + coef[3] * x * x + coef[4] * x * y +
         coef[5] * y * y - z;
}

// Loads the scaled offsets u_m = (q_m - p_i) / r_i and the Gaussian weights (SPEC 1.1).
// Returns r_i.
inline float pj_load_neighbourhood(__global const float4* pos, __global const int* row,
                                   float3 p, float3* u, float* w) {
  float r2 = 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    u[m] = pos[row[m]].xyz - p;
    r2 = fmax(r2, dot(u[m], u[m]));
  }
  float r = sqrt(r2);
  float inv = r > 0.0f ? 1.0f / r : 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    u[m] *= inv;
    w[m] = r > 0.0f ? exp(-dot(u[m], u[m])) : 1.0f;
  }
  return r;
}

// Weighted PCA (SPEC 1.2). Returns e_z (smallest eigenvector); *plane = 0 when no plane
// is defined (collinear or coincident points: the middle eigenvalue vanishes against the
// largest; float's threshold sits above its rounding, the reference's 1e-12 below it);
// *offset = the weighted centroid's height along e_z (scaled units).
inline float3 pj_pca_normal(const float3* u, const float* w, int* plane, float* offset) {
  float wsum = 0.0f;
  float3 c = (float3)(0.0f);
  for (int m = 0; m < PJ_K; ++m) {
    wsum += w[m];
    c += w[m] * u[m];
  }
  c /= wsum;
  float8 cov = pj_gamma_zero();
  for (int m = 0; m < PJ_K; ++m) cov += pj_outer_sym(u[m] - c, w[m]);
  cov /= wsum;
  float ev[3];
  float3 v0, v1, v2;
  pj_sym3_eigen(cov, ev, &v0, &v1, &v2);
  *plane = ev[1] > 1e-6f * ev[2] && ev[2] > 0.0f;
  float3 n = normalize(v0);
  *offset = dot(c, n);
  return n;
}

// R3 weights of one fit: w_m exp(-(res_m r / scale)^2), res in scaled units.
inline void pj_robust_weights(const float3* u, float3 ex, float3 ey, float3 ez,
                              const float* coef, float r_over_scale, float* rho) {
  for (int m = 0; m < PJ_K; ++m) {
    float t = pj_residual(u[m], ex, ey, ez, coef) * r_over_scale;
    rho[m] = exp(-t * t);
  }
}

// The fit weights: Gaussian, times the robust ones when asked.
inline void pj_fit_weights(const float* w, const float* rho, int use_rho, float* v) {
  for (int m = 0; m < PJ_K; ++m) v[m] = use_rho ? w[m] * rho[m] : w[m];
}

// R3 start: IRLS on the PCA plane (mode seeking), `iterations` rounds: the plane through
// the robustly weighted centroid, its residual weights, the PCA of the reweighted points.
// Across a crease the plane locks onto the side with most weight. Leaves the plane's
// residual weights in rho for the first quadric fit; returns the normal (and frame).
inline float3 pj_robust_plane(const float3* u, const float* w, float3 ez, float r_over_scale,
                              int iterations, float* rho, float3* ex, float3* ey) {
  for (int it = 0; it < iterations; ++it) {
    float3 c = (float3)(0.0f);
    float wsum = 0.0f;
    for (int m = 0; m < PJ_K; ++m) {
      c += w[m] * rho[m] * u[m];
      wsum += w[m] * rho[m];
    }
    if (!(wsum > 0.0f)) break;
    c /= wsum;
    float v[PJ_K];
    for (int m = 0; m < PJ_K; ++m) {
      float t = dot(u[m] - c, ez) * r_over_scale;
      rho[m] = exp(-t * t);
      v[m] = w[m] * rho[m];
    }
    int plane;
    float off;
    float3 n = pj_pca_normal(u, v, &plane, &off);
    if (!plane || !all(isfinite(n))) break;
    ez = n;
    pj_complete_frame(ez, ex, ey);
  }
  return ez;
}

// What SPEC 1 steps 1-5 leave for one point.
typedef struct {
  float r;            // r_i
  float3 ex, ey, ez;  // final frame (before the Monge rotation)
  float coef[6];      // final 4-parameter fit (c, 0, 0, d, e, f), scaled units
  int status;         // 0 = jet, 1 = plane fallback, 2 = no plane
  float plane_offset; // plane fallback: height of the PCA plane, scaled units
} PjFit;

// Steps 1-5 (R3 when weight_scale > 0): PCA start, frame_iterations quadric fits each
// followed by the minimal rotation onto the fit's normal, the final Monge fit.
// u, w and rho are left with the scaled offsets, Gaussian and robust weights.
inline PjFit pj_fit_jet(__global const float4* pos, __global const int* row, float3 p,
                        int frame_iterations, int plane_iterations, float weight_scale,
                        float3* u, float* w, float* rho) {
  PjFit f;
  f.status = 2;
  f.plane_offset = 0.0f;
  f.ez = (float3)(0.0f, 0.0f, 1.0f);
  f.ex = (float3)(1.0f, 0.0f, 0.0f);
  f.ey = (float3)(0.0f, 1.0f, 0.0f);
  for (int i = 0; i < 6; ++i) f.coef[i] = 0.0f;
  f.r = pj_load_neighbourhood(pos, row, p, u, w);
  if (!(f.r > 0.0f) || !isfinite(f.r)) return f;  // all neighbours coincide

  int plane;
  float3 ez = pj_pca_normal(u, w, &plane, &f.plane_offset);
  float3 ex, ey;
  pj_complete_frame(ez, &ex, &ey);
  f.ex = ex; f.ey = ey; f.ez = ez;
  if (!plane) return f;  // collinear
  f.status = 1;

  const int robust = weight_scale > 0.0f;
  const float r_over_scale = robust ? f.r / weight_scale : 0.0f;
  float v[PJ_K], coef[6];
  for (int m = 0; m < PJ_K; ++m) rho[m] = 1.0f;
  if (robust) ez = pj_robust_plane(u, w, ez, r_over_scale, plane_iterations, rho, &ex, &ey);
  for (int it = 0; it < frame_iterations; ++it) {
    // R3: the previous fit's residuals reweight (IRLS) from the second iteration on, or
    // from the first after the robust plane; if they leave too few points to fit, this
    // iteration uses the Gaussian weights.
    const int use_rho = robust && (it > 0 || plane_iterations > 0);
    pj_fit_weights(w, rho, use_rho, v);
    if (!pj_fit(u, v, ex, ey, ez, 1, coef)) {
      if (!use_rho) return f;
      pj_fit_weights(w, rho, 0, v);
      if (!pj_fit(u, v, ex, ey, ez, 1, coef)) return f;
    }
    if (robust) pj_robust_weights(u, ex, ey, ez, coef, r_over_scale, rho);
    // SPEC 1.4: normal normalize(-a, -b, 1) in the current frame, minimal rotation;
    // a, b are slopes, unchanged by the 1/r scaling.
    const float3 nl = normalize((float3)(-coef[1], -coef[2], 1.0f));
    const float3 nz = normalize(nl.x * ex + nl.y * ey + nl.z * ez);
    ex = pj_min_rotate(ez, nz, ex);
    ex = normalize(ex - nz * dot(nz, ex));
    ez = nz;
    ey = cross(ez, ex);
  }
  // Step 5 with the robust weights of the last fit.
  const int use_rho = robust && frame_iterations > 0;
  pj_fit_weights(w, rho, use_rho, v);
  if (!pj_fit(u, v, ex, ey, ez, 0, coef)) {
    if (!use_rho) return f;
    pj_fit_weights(w, rho, 0, v);
    if (!pj_fit(u, v, ex, ey, ez, 0, coef)) return f;
  }
  f.status = 0;
  f.ex = ex; f.ey = ey; f.ez = ez;
  for (int i = 0; i < 6; ++i) f.coef[i] = coef[i];
  return f;
}

// R4 (robust): q = exp(-rejected / 0.2), rejected = the fraction of the Gaussian weight
// that the Welsch weights of scale quality_scale reject. Paper (step 7):
// q = exp(-sum w exp(-s_d^2 / n^2)). Residuals n of the final fit, world units, c included.
inline float pj_quality(const float3* u, const float* w, const PjFit* f, float sd,
                        float quality_scale) {
  if (quality_scale > 0.0f) {
    const float s = f->r / quality_scale;
    float rejected = 0.0f, total = 0.0f;
    for (int m = 0; m < PJ_K; ++m) {
      float t = pj_residual(u[m], f->ex, f->ey, f->ez, f->coef) * s;
      rejected += w[m] * (1.0f - exp(-t * t));
      total += w[m];
    }
    return exp(-(rejected / total) / 0.2f);
  }
  const float sd2 = sd * sd;
  float cost = 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    float n = pj_residual(u[m], f->ex, f->ey, f->ez, f->coef) * f->r;
    if (n != 0.0f) cost += w[m] * exp(-sd2 / (n * n));
  }
  return exp(-cost);
}

// SPEC 1 for every point. weight_scale = c_r sigma_n (R3; 0 = Gaussian weights only),
// quality_scale = c_r max(sigma_n, floor) (R4; 0 = the paper quality with sd).
__kernel void pj_estimate_jets(__global const float4* pos, __global const int* table,
                               int row0, int table_row0, int n_rows, float sd,
                               float weight_scale, float quality_scale, int frame_iterations,
                               int plane_iterations,
                               __global float4* origin_out, __global float4* normal_out,
                               __global float8* gamma_out, __global int* flags_out,
                               __global int* counters) {
  const int li = get_global_id(0);
  if (li >= n_rows) return;
  const int i = row0 + li;
  __global const int* row = table + (size_t)(i - table_row0) * PJ_K;
  const float3 p = pos[i].xyz;

  float3 u[PJ_K];
  float w[PJ_K], rho[PJ_K];
  PjFit f = pj_fit_jet(pos, row, p, frame_iterations, plane_iterations, weight_scale, u, w,
                       rho);

  float4 origin = (float4)(p, 0.0f);
  float8 gamma = pj_gamma_zero();
  float quality = 0.0f;
  int ok = f.status == 0;
  if (ok) {
    quality = pj_quality(u, w, &f, sd, quality_scale);
    // SPEC 1.6: origin moves along the normal by c; Gamma = 1/2 Hessian, world units:
    // d x^2 + e x y + f y^2 = t^T Gamma t with t = x e_x + y e_y.
    const float c = f.coef[0] * f.r, inv_r = 1.0f / f.r;
    origin = (float4)(p + c * f.ez, c);
    gamma = pj_outer_sym(f.ex, f.coef[3] * inv_r) + pj_outer_sym(f.ey, f.coef[5] * inv_r) +
            pj_sym_pair(f.ex, f.ey, 0.5f * f.coef[4] * inv_r);
    ok = isfinite(quality) && all(isfinite(origin)) && all(isfinite(gamma));
  }
  if (!ok && f.status != 2) {
    // Degenerate with a plane (SPEC 1): p_i moved onto its PCA plane, zero curvature.
    // pj_fit_jet left the PCA frame in f when it failed; recompute it when a late check did.
    int plane;
    float off;
    f.ez = pj_pca_normal(u, w, &plane, &off);
    const float c = off * f.r;
    origin = (float4)(p + c * f.ez, c);
    gamma = pj_gamma_zero();
    quality = 0.0f;
  }
  if (!ok) {
    flags_out[i] = PJ_FLAG_DEGENERATE;
    atomic_inc(&counters[0]);
  } else {
    flags_out[i] = 0;
  }
  normal_out[i] = (float4)(f.ez, quality);
  origin_out[i] = origin;
  gamma_out[i] = gamma;
}

// R2: per point |c| of the plain jet over the standard deviation factor of its own
// residual (leverage): Var(r_0) = sigma^2 (1 - 2 [A^-1]_00 + e_0^T A^-1 B A^-1 e_0),
// A = X^T W X, B = X^T W^2 X of the quadric design in the final frame. -1: no sample.
__kernel void pj_noise_samples(__global const float4* pos, __global const int* table, int row0,
                               int table_row0, int n_rows, int frame_iterations,
                               __global float* out) {
  const int li = get_global_id(0);
  if (li >= n_rows) return;
  const int i = row0 + li;
  __global const int* row = table + (size_t)(i - table_row0) * PJ_K;
  float3 u[PJ_K];
  float w[PJ_K], rho[PJ_K];
  PjFit f = pj_fit_jet(pos, row, pos[i].xyz, frame_iterations, 0, 0.0f, u, w, rho);
  float sample = -1.0f;
  if (f.status == 0) {
    // With sqrt(W) X = Q R: A = R^T R, so [A^-1]_00 = |y|^2 for y = R^-T e_0, and
    // e_0^T A^-1 B A^-1 e_0 = sum_m w_m (Q y)_m^2.
    float X[6 * PJ_K], b[PJ_K], R[36], x[6];
    pj_design(u, w, f.ex, f.ey, f.ez, 1, X, b);
    if (pj_qr_lsq(X, b, 6, R, x)) {
      float y[6];
      for (int a = 0; a < 6; ++a) {  // R^T y = e_0
        float t = a == 0 ? 1.0f : 0.0f;
        for (int k = 0; k < a; ++k) t -= R[k * 6 + a] * y[k];
        y[a] = t / R[a * 6 + a];
      }
      float yy = 0.0f, wqy = 0.0f;
      for (int a = 0; a < 6; ++a) yy += y[a] * y[a];
      for (int m = 0; m < PJ_K; ++m) {
        float qy = 0.0f;
        for (int a = 0; a < 6; ++a) qy += X[a * PJ_K + m] * y[a];
        wqy += w[m] * qy * qy;
      }
      const float factor = 1.0f - 2.0f * yy + wqy;
      if (factor > 0.0f) sample = fabs(f.coef[0] * f.r) / sqrt(factor);
    }
  }
  out[i] = sample;
}

// Principal curvatures and direction of every jet, for reading results back (SPEC 7).
__kernel void pj_jet_principal(__global const float4* normal, __global const float8* gamma,
                               int n, __global float4* out) {
  const int i = get_global_id(0);
  if (i >= n) return;
  const float3 nz = normal[i].xyz;
  float3 bx, by, e1;
  pj_complete_frame(nz, &bx, &by);
  float k1, k2;
  pj_principal(gamma[i], nz, bx, by, &k1, &k2, &e1);
  out[2 * i] = (float4)(k1, k2, 0.0f, 0.0f);
  out[2 * i + 1] = (float4)(e1, 0.0f);
}
