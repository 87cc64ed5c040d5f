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
// Positions come as float hi + lo parts (pos_lo = what float dropped of the double): the
// offsets then keep float precision relative to their own length, not to the cloud's
// extent; noise far below the extent (a scanner's, 1e-4 of the model) needs that for the
// R4 energy. Returns r_i.
inline float pj_load_neighbourhood(__global const float4* pos, __global const float4* pos_lo,
                                   __global const int* row, int i, float3* u, float* w) {
  const float3 p = pos[i].xyz, p_lo = pos_lo[i].xyz;
  float r2 = 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    u[m] = (pos[row[m]].xyz - p) + (pos_lo[row[m]].xyz - p_lo);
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

// A weighted PCA plane (SPEC 1.2) in scaled coordinates: centroid c, frame with e_x the
// largest and e_z the smallest eigenvector (as the reference's LocalPca), and whether a
// plane is defined (not collinear nor coincident: the middle eigenvalue does not vanish
// against the largest; float's threshold sits above its rounding, the reference's 1e-12
// below it).
typedef struct {
  float3 c, ex, ey, ez;
  int defined;
} PjPlane;

inline PjPlane pj_pca(const float3* u, const float* w) {
  PjPlane pl;
  float wsum = 0.0f;
  float3 c = (float3)(0.0f);
  for (int m = 0; m < PJ_K; ++m) {
    wsum += w[m];
    c += w[m] * u[m];
  }
  pl.defined = wsum > 0.0f;
  c = pl.defined ? c / wsum : (float3)(0.0f);
  float8 cov = pj_gamma_zero();
  for (int m = 0; m < PJ_K; ++m) cov += pj_outer_sym(u[m] - c, w[m]);
  if (pl.defined) cov /= wsum;
  float ev[3];
  float3 v0, v1, v2;
  pj_sym3_eigen(cov, ev, &v0, &v1, &v2);
  pl.defined = pl.defined && ev[1] > 1e-6f * ev[2] && ev[2] > 0.0f;
  pl.c = c;
  pl.ez = normalize(v0);
  pl.ex = normalize(v2 - pl.ez * dot(pl.ez, v2));
  pl.ey = cross(pl.ez, pl.ex);
  return pl;
}

// Welsch weight of a residual t (already divided by c_r sigma_n).
inline float pj_welsch(float t) { return exp(-t * t); }

// Welsch support sum w exp(-(d / (c_r sigma_n))^2) of the plane (c, n); ros = r_i / (c_r sigma_n).
inline float pj_plane_support(const float3* u, const float* w, float3 c, float3 n, float ros) {
  float sum = 0.0f;
  for (int m = 0; m < PJ_K; ++m) sum += w[m] * pj_welsch(dot(u[m] - c, n) * ros);
  return sum;
}

inline void pj_plane_rho(const float3* u, float3 c, float3 n, float ros, float* rho) {
  for (int m = 0; m < PJ_K; ++m) rho[m] = pj_welsch(dot(u[m] - c, n) * ros);
}

// R3, side selection (the reference's select_side): candidates are the PCA plane and the
// PCA planes of the half-neighbourhoods cut by lines through p_i in 4 tangent directions;
// the best Welsch-supported one is polished by 3 IRLS rounds and its Welsch weights
// (plane_rho) stay on in every later fit. A plane that less than half the neighbourhood's
// weight supports selects nothing (plane_rho = 1, the PCA frame).
#define PJ_SPLIT_DIRECTIONS 4
#define PJ_PLANE_ITERATIONS 3
#define PJ_MIN_PLANE_SUPPORT 0.5f
inline PjPlane pj_select_side(const float3* u, const float* w, PjPlane pca, float ros,
                              float* plane_rho) {
  PjPlane best = pca;
  float best_support = pj_plane_support(u, w, best.c, best.ez, ros);
  float v[PJ_K];
  for (int d = 0; d < PJ_SPLIT_DIRECTIONS; ++d) {
    const float angle = M_PI_F * (float)d / (float)PJ_SPLIT_DIRECTIONS;
    const float3 cut = cos(angle) * pca.ex + sin(angle) * pca.ey;
    for (int side = -1; side <= 1; side += 2) {
      for (int m = 0; m < PJ_K; ++m) v[m] = (float)side * dot(u[m], cut) >= 0.0f ? w[m] : 0.0f;
      const PjPlane part = pj_pca(u, v);
      if (!part.defined) continue;
      const float support = pj_plane_support(u, w, part.c, part.ez, ros);
      if (support > best_support) {
        best_support = support;
        best = part;
      }
    }
  }
  for (int it = 0; it < PJ_PLANE_ITERATIONS; ++it) {
    pj_plane_rho(u, best.c, best.ez, ros, plane_rho);
    for (int m = 0; m < PJ_K; ++m) v[m] = w[m] * plane_rho[m];
    const PjPlane polished = pj_pca(u, v);
    if (!polished.defined) break;
    best = polished;
  }
  pj_plane_rho(u, best.c, best.ez, ros, plane_rho);
  float support = 0.0f, total = 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    support += w[m] * plane_rho[m];
    total += w[m];
  }
  if (support < PJ_MIN_PLANE_SUPPORT * total) {
    for (int m = 0; m < PJ_K; ++m) plane_rho[m] = 1.0f;
    return pca;
  }
  return best;
}

// The fit weights: Gaussian, times the robust ones (R3) when asked.
inline void pj_fit_weights(const float* w, const float* plane_rho, const float* fit_rho,
                           int robust, float* v) {
  for (int m = 0; m < PJ_K; ++m) v[m] = robust ? w[m] * plane_rho[m] * fit_rho[m] : w[m];
}

// What SPEC 1 steps 1-5 leave for one point.
typedef struct {
  float r;            // r_i
  float3 ex, ey, ez;  // final frame (before the Monge rotation)
  float coef[6];      // final 4-parameter fit (c, 0, 0, d, e, f), scaled units
  int status;         // 0 = jet, 1 = plane fallback, 2 = no plane
  PjPlane pca;        // the PCA plane (the fallback)
} PjFit;

// Steps 1-5 (R3 when robust_scale > 0): PCA start (side selection), frame_iterations
// quadric fits each followed by the minimal rotation onto the fit's normal, the final
// Monge fit. u and w are left with the scaled offsets and Gaussian weights.
inline PjFit pj_fit_jet(__global const float4* pos, __global const float4* pos_lo,
                        __global const int* row, int i, int frame_iterations,
                        float robust_scale, float3* u, float* w) {
  PjFit f;
  f.status = 2;
  f.ez = (float3)(0.0f, 0.0f, 1.0f);
  f.ex = (float3)(1.0f, 0.0f, 0.0f);
  f.ey = (float3)(0.0f, 1.0f, 0.0f);
  for (int i = 0; i < 6; ++i) f.coef[i] = 0.0f;
  f.r = pj_load_neighbourhood(pos, pos_lo, row, i, u, w);
  f.pca.defined = 0;
  if (!(f.r > 0.0f) || !isfinite(f.r)) return f;  // all neighbours coincide

  f.pca = pj_pca(u, w);
  f.ex = f.pca.ex; f.ey = f.pca.ey; f.ez = f.pca.ez;
  if (!f.pca.defined) return f;  // collinear
  f.status = 1;

  const int robust = robust_scale > 0.0f;
  const float ros = robust ? f.r / robust_scale : 0.0f;
  float plane_rho[PJ_K], fit_rho[PJ_K], v[PJ_K], coef[6];
  for (int m = 0; m < PJ_K; ++m) { plane_rho[m] = 1.0f; fit_rho[m] = 1.0f; }
  PjPlane start = robust ? pj_select_side(u, w, f.pca, ros, plane_rho) : f.pca;
  float3 ex = start.ex, ey = start.ey, ez = start.ez;
  for (int it = 0; it < frame_iterations; ++it) {
    // R3: weights w plane_rho fit_rho, fit_rho from the previous fit's residuals (IRLS);
    // if they leave too few points for a quadric, this round uses w alone.
    pj_fit_weights(w, plane_rho, fit_rho, robust, v);
    if (!pj_fit(u, v, ex, ey, ez, 1, coef)) {
      if (!robust) return f;
      pj_fit_weights(w, plane_rho, fit_rho, 0, v);
      if (!pj_fit(u, v, ex, ey, ez, 1, coef)) return f;
    }
    if (robust)
      for (int m = 0; m < PJ_K; ++m) fit_rho[m] = pj_welsch(pj_residual(u[m], ex, ey, ez, coef) * ros);
    // SPEC 1.4: normal normalize(-a, -b, 1) in the current frame, minimal rotation;
    // a, b are slopes, unchanged by the 1/r scaling.
    const float3 nl = normalize((float3)(-coef[1], -coef[2], 1.0f));
    const float3 nz = normalize(nl.x * ex + nl.y * ey + nl.z * ez);
    ex = pj_min_rotate(ez, nz, ex);
    ex = normalize(ex - nz * dot(nz, ex));
    ez = nz;
    ey = cross(ez, ex);
  }
  // Step 5 with the same robust weights.
  pj_fit_weights(w, plane_rho, fit_rho, robust, v);
  if (!pj_fit(u, v, ex, ey, ez, 0, coef)) {
    if (!robust) return f;
    pj_fit_weights(w, plane_rho, fit_rho, 0, v);
    if (!pj_fit(u, v, ex, ey, ez, 0, coef)) return f;
  }
  f.status = 0;
  f.ex = ex; f.ey = ey; f.ez = ez;
  for (int i = 0; i < 6; ++i) f.coef[i] = coef[i];
  return f;
}

// Residual n_m of the final fit, world units.
inline float pj_world_residual(const float3* u, int m, const PjFit* f) {
  return pj_residual(u[m], f->ex, f->ey, f->ez, f->coef) * f->r;
}

// Solves R^T y = v for the upper-triangular R (6 x 6, row-major) that pj_qr_lsq keeps.
inline void pj_solve_rt(const float* R, const float* v, float* y) {
  for (int a = 0; a < 6; ++a) {
    float t = v[a];
    for (int k = 0; k < a; ++k) t -= R[k * 6 + a] * y[k];
    y[a] = t / R[a * 6 + a];
  }
}

// The plain quadric design of the final frame (Gaussian weights): its QR's R, so that
// A = X^T W X = R^T R. Only R is used below: MGS's Q loses orthogonality in float by
// eps cond(X), R does not. Returns 0 when the design is degenerate.
inline int pj_plain_r(const float3* u, const float* w, const PjFit* f, float* R) {
  float X[6 * PJ_K], b[PJ_K], x[6];
  pj_design(u, w, f->ex, f->ey, f->ez, 1, X, b);
  return pj_qr_lsq(X, b, 6, R, x);
}

// The row phi_m = (1, x, y, x^2, xy, y^2) of neighbour m in the final frame.
inline void pj_quadric_row(float3 u, const PjFit* f, float* phi) {
  const float x = dot(u, f->ex), y = dot(u, f->ey);
  phi[0] = 1.0f; phi[1] = x; phi[2] = y; phi[3] = x * x; phi[4] = x * y; phi[5] = y * y;
}

// tr(A^-1 B) for A = X^T W X, B = X^T W^2 X of the plain quadric in the final frame (the
// fit's effective number of parameters) = sum_m w_m^2 |R^-T phi_m|^2. -1: degenerate.
inline float pj_effective_parameters(const float3* u, const float* w, const PjFit* f) {
  float R[36];
  if (!pj_plain_r(u, w, f, R)) return -1.0f;
  float tr = 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    float phi[6], y[6];
    pj_quadric_row(u[m], f, phi);
    pj_solve_rt(R, phi, y);
    float yy = 0.0f;
    for (int a = 0; a < 6; ++a) yy += y[a] * y[a];
    tr += w[m] * w[m] * yy;
  }
  return tr;
}

// ln of the quality, which is what the device keeps: robust qualities reach exp(-400) at
// creases, far below float's range, and W_ij = q_j exp(-e) only ever needs e - ln q_j.
// Paper (step 7): ln q = -sum w exp(-s_d^2 / n^2). Robust (R4): the residual energy in
// units of what noise sigma_n alone leaves, E = sum w n^2 / (sigma_n^2 dof),
// dof = sum w - tr(A^-1 B); ln q = -max(0, E - 1) / 0.25. Residuals n of the final fit,
// world units, c included; w the Gaussian weights.
#define PJ_QUALITY_TAU 0.25f
inline float pj_log_quality(const float3* u, const float* w, const PjFit* f, float sd,
                            int robust_quality, float noise_sigma) {
  if (robust_quality) {
    float energy = 0.0f, total = 0.0f;
    for (int m = 0; m < PJ_K; ++m) {
      const float n = pj_world_residual(u, m, f);
      energy += w[m] * n * n;
      total += w[m];
    }
    const float tr = pj_effective_parameters(u, w, f);
    const float dof = total - tr;
    if (!(tr >= 0.0f) || !(dof > 0.0f) || !(noise_sigma > 0.0f))
      return energy == 0.0f ? 0.0f : -INFINITY;
    const float e = energy / (noise_sigma * noise_sigma * dof);
    return -fmax(0.0f, e - 1.0f) / PJ_QUALITY_TAU;
  }
  const float sd2 = sd * sd;
  float cost = 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    const float n = pj_world_residual(u, m, f);
    if (n != 0.0f) cost += w[m] * exp(-sd2 / (n * n));
  }
  return -cost;
}

// SPEC 1 for every point. robust_scale = c_r sigma_n (R3; 0 = Gaussian weights only);
// robust_quality with noise_sigma = max(sigma_n, floor) (R4), else the paper quality.
__kernel void pj_estimate_jets(__global const float4* pos, __global const float4* pos_lo,
                               __global const int* table,
                               int row0, int table_row0, int n_rows, float sd,
                               float robust_scale, int robust_quality, float noise_sigma,
                               int frame_iterations, __global float4* origin_out,
                               __global float4* normal_out, __global float8* gamma_out,
                               __global int* flags_out, __global int* counters) {
  const int li = get_global_id(0);
  if (li >= n_rows) return;
  const int i = row0 + li;
  __global const int* row = table + (size_t)(i - table_row0) * PJ_K;
  const float3 p = pos[i].xyz;

  float3 u[PJ_K];
  float w[PJ_K];
  PjFit f = pj_fit_jet(pos, pos_lo, row, i, frame_iterations, robust_scale, u, w);

  float4 origin = (float4)(p, 0.0f);
  float8 gamma = pj_gamma_zero();
  float log_q = -INFINITY;  // q = 0
  int ok = f.status == 0;
  if (ok) {
    log_q = pj_log_quality(u, w, &f, sd, robust_quality, noise_sigma);
    // SPEC 1.6: origin moves along the normal by c; Gamma = 1/2 Hessian, world units:
    // d x^2 + e x y + f y^2 = t^T Gamma t with t = x e_x + y e_y.
    const float c = f.coef[0] * f.r, inv_r = 1.0f / f.r;
    origin = (float4)(p + c * f.ez, c);
    gamma = pj_outer_sym(f.ex, f.coef[3] * inv_r) + pj_outer_sym(f.ey, f.coef[5] * inv_r) +
            pj_sym_pair(f.ex, f.ey, 0.5f * f.coef[4] * inv_r);
    ok = !isnan(log_q) && all(isfinite(origin)) && all(isfinite(gamma));
  }
  float3 normal = f.ez;
  if (!ok && f.status != 2) {
    // Degenerate with a plane (SPEC 1): p_i moved onto its PCA plane, zero curvature.
    normal = f.pca.ez;
    const float c = dot(f.pca.c, f.pca.ez) * f.r;
    origin = (float4)(p + c * normal, c);
    gamma = pj_gamma_zero();
    log_q = -INFINITY;
  }
  if (!ok) {
    flags_out[i] = PJ_FLAG_DEGENERATE;
    atomic_inc(&counters[0]);
  } else {
    flags_out[i] = 0;
  }
  normal_out[i] = (float4)(normal, log_q);
  origin_out[i] = origin;
  gamma_out[i] = gamma;
}

// R2 (the reference's noise_sample), from R of the plain quadric in the final frame
// (pj_plain_r): s^2 = energy / dof, the Gaussian-weighted residual energy sum w n^2 of
// the final fit (world units) over dof = sum w - tr(A^-1 B), A = X^T W X, B = X^T W^2 X
// (the numbers of pj_log_quality's R4 normaliser; tr as pj_effective_parameters sums it,
// from the R at hand), unbiased for sigma^2. s^2 is close to sigma^2 chi2_nu / nu,
// nu = dof^2 / tr(M^2) (Satterthwaite), tr(M^2) = sum w^2 - 2 tr(A^-1 C) + tr((A^-1 B)^2),
// C = X^T W^3 X; with y_m = R^-T phi_m: tr(A^-1 B) = sum w^2 |y|^2, tr(A^-1 C) =
// sum w^3 |y|^2, and A^-1 B ~ S = sum w^2 y y^T (R^-T B R^-1), tr(S^2) = |S|_F^2.
// Returns s / sqrt(h^3 seen): h^3 the Wilson-Hilferty median (1 - 2 / (9 nu))^3, seen the
// k-NN selection's 1 - 2.9 (s / r_i)^2 (at least 0.5); r in world units. -1: none.
#define PJ_NOISE_SELECTION 2.9f
#define PJ_NOISE_MAX_UNSEEN 0.5f
inline float pj_noise_sample(const float3* u, const float* w, const PjFit* f, const float* R) {
  float S[21];
  for (int a = 0; a < 21; ++a) S[a] = 0.0f;
  float energy = 0.0f, total = 0.0f, w2 = 0.0f, tr = 0.0f, trc = 0.0f;
  for (int m = 0; m < PJ_K; ++m) {
    const float n = pj_world_residual(u, m, f);
    energy += w[m] * n * n;
    total += w[m];
    float phi[6], y[6];
    pj_quadric_row(u[m], f, phi);
    pj_solve_rt(R, phi, y);
    const float ww = w[m] * w[m];
    float yy = 0.0f;
    for (int a = 0; a < 6; ++a) yy += y[a] * y[a];
    w2 += ww;
    tr += ww * yy;
    trc += ww * w[m] * yy;
    int idx = 0;
    for (int a = 0; a < 6; ++a)
      for (int b = a; b < 6; ++b) S[idx++] += ww * y[a] * y[b];
  }
  const float dof = total - tr;
  if (!(dof > 0.0f) || !isfinite(energy)) return -1.0f;
  float trs2 = 0.0f;
  int idx = 0;
  for (int a = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b, ++idx) trs2 += (a == b ? 1.0f : 2.0f) * S[idx] * S[idx];
  const float trm2 = w2 - 2.0f * trc + trs2;
  const float nu = trm2 > 0.0f ? dof * dof / trm2 : dof;
  const float h = 1.0f - 2.0f / (9.0f * nu);
  const float s2 = energy / dof;
  const float seen = fmax(1.0f - PJ_NOISE_MAX_UNSEEN, 1.0f - PJ_NOISE_SELECTION * s2 / (f->r * f->r));
  return h > 0.0f ? sqrt(s2 / (h * h * h * seen)) : -1.0f;
}

// R2, per point of the plain jet, out[2i] and out[2i + 1] (-1: no sample; both together):
//  - residual: sqrt(energy / dof), calibrated so that its median over points is sigma_n
//    (pj_noise_sample), for R3 and R4;
//  - offset: |c| over the standard deviation factor of its own residual (leverage):
//    Var(r_0) = sigma^2 (1 - 2 [A^-1]_00 + e_0^T A^-1 B A^-1 e_0), the unit of the
//    filters' range widths.
__kernel void pj_noise_samples(__global const float4* pos, __global const float4* pos_lo,
                               __global const int* table, int row0,
                               int table_row0, int n_rows, int frame_iterations,
                               __global float* out) {
  const int li = get_global_id(0);
  if (li >= n_rows) return;
  const int i = row0 + li;
  __global const int* row = table + (size_t)(i - table_row0) * PJ_K;
  float3 u[PJ_K];
  float w[PJ_K];
  PjFit f = pj_fit_jet(pos, pos_lo, row, i, frame_iterations, 0.0f, u, w);
  float offset = -1.0f, residual = -1.0f;
  float R[36];
  if (f.status == 0 && pj_plain_r(u, w, &f, R)) {
    // z = A^-1 e_0 = R^-1 R^-T e_0; [A^-1]_00 = z_0, e_0^T A^-1 B A^-1 e_0 = sum w^2 (phi.z)^2.
    float e0[6] = {1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 0.0f}, y[6], z[6];
    pj_solve_rt(R, e0, y);
    for (int a = 5; a >= 0; --a) {  // R z = y
      float t = y[a];
      for (int k = a + 1; k < 6; ++k) t -= R[a * 6 + k] * z[k];
      z[a] = t / R[a * 6 + a];
    }
    float zbz = 0.0f;
    for (int m = 0; m < PJ_K; ++m) {
      float phi[6];
      pj_quadric_row(u[m], &f, phi);
      float pz = 0.0f;
      for (int a = 0; a < 6; ++a) pz += phi[a] * z[a];
      zbz += w[m] * w[m] * pz * pz;
    }
    const float factor = 1.0f - 2.0f * z[0] + zbz;
    if (factor > 0.0f) {
      offset = fabs(f.coef[0] * f.r) / sqrt(factor);
      residual = pj_noise_sample(u, w, &f, R);
    }
  }
  out[2 * i] = offset >= 0.0f ? residual : -1.0f;
  out[2 * i + 1] = residual >= 0.0f ? offset : -1.0f;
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
