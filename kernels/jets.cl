// §3 (and §2-§4 of the robust profile): jet fitting, PJ_W points per work-item.
// Port of src/reference/jets.cpp in float: local coordinates are scaled by 1/r_i before
// any system is formed (§3), which is what keeps float32 accurate.
//
// Each work-item fits PJ_W points, one per lane (common.cl, "lanes"). A lane whose fit
// fails keeps computing harmless numbers that are never stored.

// The rotation of least angle taking unit `from` to unit `to`, applied to v
// (Rodrigues with w = from x to, c = from . to; c > -1 assumed).
inline v3 v3_min_rotate(v3 from, v3 to, v3 v) {
  const v3 w = v3_cross(from, to);
  const vf c = v3_dot(from, to);
  return v3_add(v3_add(v3_scale(v, c), v3_cross(w, v)), v3_scale(w, v3_dot(w, v) / (1.0f + c)));
}

// ---- symmetric 3x3 eigen-decomposition (cyclic Jacobi), eigenvalues ascending ----
// A fixed number of sweeps without early exits (every lane does the same work); float
// converges in 4.
#define PJ_JACOBI_SWEEPS 6

// One rotation annihilating a_pq (Numerical Recipes' form, stable for tiny a_pq); the
// third index is r. v_p, v_q are the eigenvector columns p and q.
#define PJ_JACOBI_ROTATE(app, aqq, apq, arp, arq, vp, vq)                                          \
  {                                                                                                \
    const vf theta_ = (aqq - app) / (2.0f * apq);                                                  \
    const vf t_ = select(sign(theta_) / (fabs(theta_) + sqrt(theta_ * theta_ + 1.0f)), (vf)(0.0f), \
                         apq == 0.0f);                                                             \
    const vf c_ = rsqrt(t_ * t_ + 1.0f), s_ = t_ * c_;                                             \
    app -= t_ * apq;                                                                               \
    aqq += t_ * apq;                                                                               \
    apq = 0.0f;                                                                                    \
    const vf g_ = arp, h_ = arq;                                                                   \
    arp = c_ * g_ - s_ * h_;                                                                       \
    arq = s_ * g_ + c_ * h_;                                                                       \
    const v3 vp_ = vp, vq_ = vq;                                                                   \
    vp = v3_sub(v3_scale(vp_, c_), v3_scale(vq_, s_));                                             \
    vq = v3_add(v3_scale(vp_, s_), v3_scale(vq_, c_));                                             \
  }

// Swaps (ea, va) and (eb, vb) in the lanes where ea > eb.
#define PJ_SORT_PAIR(ea, eb, va, vb) \
  {                                  \
    const vi m_ = ea > eb;           \
    const vf ea_ = ea;               \
    const v3 va_ = va;               \
    ea = select(ea, eb, m_);         \
    eb = select(eb, ea_, m_);        \
    va = v3_select(va, vb, m_);      \
    vb = v3_select(vb, va_, m_);     \
  }

inline void pj_sym3_eigen(vsym g, vf* ev, v3* v0, v3* v1, v3* v2) {
  vf a00 = g.xx, a01 = g.xy, a02 = g.xz, a11 = g.yy, a12 = g.yz, a22 = g.zz;
  v3 c0 = v3_splat(1.0f, 0.0f, 0.0f), c1 = v3_splat(0.0f, 1.0f, 0.0f),
     c2 = v3_splat(0.0f, 0.0f, 1.0f);
  for (int sweep = 0; sweep < PJ_JACOBI_SWEEPS; ++sweep) {
    PJ_JACOBI_ROTATE(a00, a11, a01, a02, a12, c0, c1)  // (p, q, r) = (0, 1, 2)
    PJ_JACOBI_ROTATE(a00, a22, a02, a01, a12, c0, c2)  // (0, 2, 1): a_10 = a01, a_12 = a12
    PJ_JACOBI_ROTATE(a11, a22, a12, a01, a02, c1, c2)  // (1, 2, 0): a_01, a_02
  }
  PJ_SORT_PAIR(a00, a11, c0, c1)
  PJ_SORT_PAIR(a11, a22, c1, c2)
  PJ_SORT_PAIR(a00, a11, c0, c1)
  ev[0] = a00;
  ev[1] = a11;
  ev[2] = a22;
  *v0 = c0;
  *v1 = c1;
  *v2 = c2;
}

// ---- weighted least squares ----
// Reciprocal condition below which a fit is degenerate (§3: collinear points, fewer
// than 6 distinct points, points on one conic). The reference path asks LDLT's rcond of
// the normal equations for 1e-10; the QR below sees cond(sqrt(W) X) = sqrt(cond(A)), so
// the same limit is 1e-5 on the ratio of R's diagonal entries.
#define PJ_MIN_RDIAG_RATIO 1e-5f

// Weighted least squares by modified Gram-Schmidt QR of sqrt(W) X: float keeps
// eps * cond(X) digits instead of the normal equations' eps * cond(X)^2.
// X is k x n (column-major, overwritten by Q), b (length k) the right-hand side.
// x = argmin |sqrt(W) (X x - b)| and R (n x n, upper, row-major) in the lanes of the
// returned mask; the other lanes are degenerate.
inline vi pj_qr_lsq(vf* X, vf* b, int k, int n, vf* R, vf* x) {
  vf rmax = 0.0f;
  vi ok = PJ_ALL;
  for (int j = 0; j < n; ++j) {
    vf* aj = X + j * k;
    for (int i = 0; i < j; ++i) {
      const vf* qi = X + i * k;
      vf r = 0.0f;
      for (int m = 0; m < k; ++m) r += qi[m] * aj[m];
      R[i * 6 + j] = r;
      for (int m = 0; m < k; ++m) aj[m] -= r * qi[m];
    }
    vf nn = 0.0f;
    for (int m = 0; m < k; ++m) nn += aj[m] * aj[m];
    vf rjj = sqrt(nn);
    rmax = fmax(rmax, rjj);
    const vi good = rjj > PJ_MIN_RDIAG_RATIO * rmax;
    ok &= good;
    rjj = select((vf)(1.0f), rjj, good);
    R[j * 6 + j] = rjj;
    const vf inv = 1.0f / rjj;
    for (int m = 0; m < k; ++m) aj[m] *= inv;
    // The right-hand side as one more column (MGS): c_j = q_j . b, b -= c_j q_j.
    vf c = 0.0f;
    for (int m = 0; m < k; ++m) c += aj[m] * b[m];
    for (int m = 0; m < k; ++m) b[m] -= c * aj[m];
    x[j] = c;
  }
  for (int i = n - 1; i >= 0; --i) {  // R x = c
    vf t = x[i];
    for (int c = i + 1; c < n; ++c) t -= R[i * 6 + c] * x[c];
    x[i] = t / R[i * 6 + i];
    ok &= isfinite(x[i]);
  }
  return ok;
}

// The local frame a fit works in.
typedef struct {
  v3 ex, ey, ez;
} vframe;

// The weighted design sqrt(w) X of §3 (full = 1: 1, x, y, x^2, xy, y^2) or §3
// (full = 0: 1, x^2, xy, y^2) and the weighted heights sqrt(w) z, in the frame fr.
inline int pj_design(const v3* u, const vf* w, int k, vframe fr, int full, vf* X, vf* b) {
  for (int m = 0; m < k; ++m) {
    const vf x = v3_dot(u[m], fr.ex), y = v3_dot(u[m], fr.ey), z = v3_dot(u[m], fr.ez);
    const vf s = sqrt(w[m]);
    X[0 * k + m] = s;
    if (full) {
      X[1 * k + m] = s * x;
      X[2 * k + m] = s * y;
      X[3 * k + m] = s * x * x;
      X[4 * k + m] = s * x * y;
      X[5 * k + m] = s * y * y;
    } else {
      X[1 * k + m] = s * x * x;
      X[2 * k + m] = s * x * y;
      X[3 * k + m] = s * y * y;
    }
    b[m] = s * z;
  }
  return full ? 6 : 4;
}

// Weighted least squares of z = c + a x + b y + d x^2 + e x y + f y^2 (full = 1, §3)
// or z = c + d x^2 + e x y + f y^2 (full = 0, §3) on the scaled offsets u.
// coef = (c, a, b, d, e, f) in scaled units (a, b = 0 when !full). Returns the lanes that
// have a fit.
inline vi pj_fit(const v3* u, const vf* w, int k, vframe fr, int full, vf* coef) {
  vf X[6 * PJ_KMAX], b[PJ_KMAX], R[36], x[6];
  const int n = pj_design(u, w, k, fr, full, X, b);
  const vi ok = pj_qr_lsq(X, b, k, n, R, x);
  if (full) {
    for (int i = 0; i < 6; ++i) coef[i] = x[i];
  } else {
    coef[0] = x[0];
    coef[1] = 0.0f;
    coef[2] = 0.0f;
    coef[3] = x[1];
    coef[4] = x[2];
    coef[5] = x[3];
  }
  return ok;
}

// Residual n_m = h(x, y) - z of one scaled offset under coef (scaled units).
inline vf pj_residual(v3 u, vframe fr, const vf* coef) {
  const vf x = v3_dot(u, fr.ex), y = v3_dot(u, fr.ey), z = v3_dot(u, fr.ez);
  return coef[0] + coef[1] * x + coef[2] * y + coef[3] * x * x + coef[4] * x * y + coef[5] * y * y -
         z;
}

// ---- neighbourhoods and planes ----
// Loads the scaled offsets u_m = (q_m - p_i) / r_i and the Gaussian weights (§3) of
// every lane. Positions come as float hi + lo parts (pos_lo = what float dropped of the
// double): the offsets then keep float precision relative to their own length, not to the
// cloud's extent; noise far below the extent (a scanner's, 1e-4 of the model) needs that
// for the §4 energy. rows[l] is lane l's row of the table. Per-point scale (§3, "Scale"):
// the entries from `base` to k count with the lane's share `wide` in [0, 1] (their weights
// times it; 0 leaves them out of every weighted sum below), and r_i is the radius of the
// first `base` entries moved by `wide` towards that of all k. Returns r_i.
inline vf pj_load_neighbourhood(__global const float4* pos, __global const float4* pos_lo,
                                __global const int* const* rows,
                                __global const int* const* wide_rows, int split, const int* pts,
                                int k, int base, vf wide, v3* u, vf* w) {
  float3 p[PJ_W], p_lo[PJ_W];
  for (int l = 0; l < PJ_W; ++l) {
    p[l] = pos[pts[l]].xyz;
    p_lo[l] = pos_lo[pts[l]].xyz;
  }
  vf r2 = 0.0f, r2_base = 0.0f;
  for (int m = 0; m < k; ++m) {
    float dx[PJ_W], dy[PJ_W], dz[PJ_W];
    for (int l = 0; l < PJ_W; ++l) {
      const int j = m < split ? rows[l][m] : wide_rows[l][m - split];
      const float3 d = (pos[j].xyz - p[l]) + (pos_lo[j].xyz - p_lo[l]);
      dx[l] = d.x;
      dy[l] = d.y;
      dz[l] = d.z;
    }
    u[m] = v3_make(pj_vload(0, dx), pj_vload(0, dy), pj_vload(0, dz));
    r2 = fmax(r2, v3_dot(u[m], u[m]));
    if (m == base - 1) r2_base = r2;
  }
  const vf r_base = sqrt(r2_base);
  const vf r = r_base + wide * (sqrt(r2) - r_base);
  const vi has_r = r > 0.0f;
  const vf inv = select((vf)(0.0f), 1.0f / r, has_r);
  for (int m = 0; m < k; ++m) {
    u[m] = v3_scale(u[m], inv);
    w[m] = select((vf)(1.0f), exp(-v3_dot(u[m], u[m])), has_r);
    if (m >= base) w[m] *= wide;
  }
  return r;
}

// A weighted PCA plane (§3) in scaled coordinates: centroid c, frame with e_x the
// largest and e_z the smallest eigenvector (as the reference's LocalPca), and the lanes
// where a plane is defined (not collinear nor coincident: the middle eigenvalue does not
// vanish against the largest; float's threshold sits above its rounding, the reference's
// 1e-12 below it).
typedef struct {
  v3 c;
  vframe fr;
  vi defined;
} PjPlane;

inline PjPlane pj_plane_select(PjPlane a, PjPlane b, vi m) {
  PjPlane r;
  r.c = v3_select(a.c, b.c, m);
  r.fr.ex = v3_select(a.fr.ex, b.fr.ex, m);
  r.fr.ey = v3_select(a.fr.ey, b.fr.ey, m);
  r.fr.ez = v3_select(a.fr.ez, b.fr.ez, m);
  r.defined = select(a.defined, b.defined, m);
  return r;
}

inline PjPlane pj_pca(const v3* u, const vf* w, int k) {
  PjPlane pl;
  vf wsum = 0.0f;
  v3 c = v3_splat(0.0f, 0.0f, 0.0f);
  for (int m = 0; m < k; ++m) {
    wsum += w[m];
    c = v3_add(c, v3_scale(u[m], w[m]));
  }
  pl.defined = wsum > 0.0f;
  const vf inv = select((vf)(0.0f), 1.0f / wsum, pl.defined);
  c = v3_scale(c, inv);
  vsym cov = vsym_zero();
  for (int m = 0; m < k; ++m) cov = vsym_add_outer(cov, v3_sub(u[m], c), w[m]);
  const vf cs = select((vf)(1.0f), inv, pl.defined);
  cov.xx *= cs;
  cov.xy *= cs;
  cov.xz *= cs;
  cov.yy *= cs;
  cov.yz *= cs;
  cov.zz *= cs;
  vf ev[3];
  v3 v0, v1, v2;
  pj_sym3_eigen(cov, ev, &v0, &v1, &v2);
  pl.defined &= (ev[1] > 1e-6f * ev[2]) & (ev[2] > 0.0f);
  pl.c = c;
  pl.fr.ez = v3_normalize(v0);
  pl.fr.ex = v3_normalize(v3_sub(v2, v3_scale(pl.fr.ez, v3_dot(pl.fr.ez, v2))));
  pl.fr.ey = v3_cross(pl.fr.ez, pl.fr.ex);
  return pl;
}

// Welsch weight of a residual t (already divided by c_r sigma_n).
inline vf pj_welsch(vf t) { return exp(-t * t); }

// Welsch support sum w exp(-(d / (c_r sigma_n))^2) of the plane (c, n); ros = r_i / (c_r sigma_n).
inline vf pj_plane_support(const v3* u, const vf* w, int k, v3 c, v3 n, vf ros) {
  vf sum = 0.0f;
  for (int m = 0; m < k; ++m) sum += w[m] * pj_welsch(v3_dot(v3_sub(u[m], c), n) * ros);
  return sum;
}

inline void pj_plane_rho(const v3* u, int k, v3 c, v3 n, vf ros, vf* rho) {
  for (int m = 0; m < k; ++m) rho[m] = pj_welsch(v3_dot(v3_sub(u[m], c), n) * ros);
}

// §3, side selection (the reference's select_side): candidates are the PCA plane and the
// PCA planes of the half-neighbourhoods cut by lines through p_i in PJ_SPLIT_DIRECTIONS
// tangent directions; the best Welsch-supported one is polished by PJ_PLANE_ITERATIONS
// IRLS rounds and its Welsch weights (plane_rho) stay on in every later fit. A plane that
// less than PJ_MIN_PLANE_SUPPORT of the neighbourhood's weight supports selects nothing
// (plane_rho = 1, the PCA frame). These constants, and PJ_QUALITY_TAU, PJ_NOISE_SELECTION
// and PJ_NOISE_MAX_UNSEEN below, are build options: the host defines them once
// (src/core/method_constants.hpp).
inline vframe pj_select_side(const v3* u, const vf* w, int k, PjPlane pca, vf ros, vf* plane_rho) {
  PjPlane best = pca;
  vf best_support = pj_plane_support(u, w, k, best.c, best.fr.ez, ros);
  vf v[PJ_KMAX];
  for (int d = 0; d < PJ_SPLIT_DIRECTIONS; ++d) {
    const float angle = M_PI_F * (float)d / (float)PJ_SPLIT_DIRECTIONS;
    const v3 cut =
        v3_add(v3_scale(pca.fr.ex, (vf)(cos(angle))), v3_scale(pca.fr.ey, (vf)(sin(angle))));
    for (int side = -1; side <= 1; side += 2) {
      for (int m = 0; m < k; ++m)
        v[m] = select((vf)(0.0f), w[m], (float)side * v3_dot(u[m], cut) >= 0.0f);
      const PjPlane part = pj_pca(u, v, k);
      const vf support = pj_plane_support(u, w, k, part.c, part.fr.ez, ros);
      const vi better = part.defined & (support > best_support);
      best_support = select(best_support, support, better);
      best = pj_plane_select(best, part, better);
    }
  }
  vi live = PJ_ALL;  // the polishing of a lane stops at its first undefined plane
  for (int it = 0; it < PJ_PLANE_ITERATIONS; ++it) {
    pj_plane_rho(u, k, best.c, best.fr.ez, ros, plane_rho);
    for (int m = 0; m < k; ++m) v[m] = w[m] * plane_rho[m];
    const PjPlane polished = pj_pca(u, v, k);
    live &= polished.defined;
    best = pj_plane_select(best, polished, live);
  }
  pj_plane_rho(u, k, best.c, best.fr.ez, ros, plane_rho);
  vf support = 0.0f, total = 0.0f;
  for (int m = 0; m < k; ++m) {
    support += w[m] * plane_rho[m];
    total += w[m];
  }
  const vi none = support < PJ_MIN_PLANE_SUPPORT * total;
  for (int m = 0; m < k; ++m) plane_rho[m] = select(plane_rho[m], (vf)(1.0f), none);
  // Oriented like the PCA frame (and right-handed), as the reference keeps it.
  const vi flip = v3_dot(best.fr.ez, pca.fr.ez) < 0.0f;
  const vf sgn = select((vf)(1.0f), (vf)(-1.0f), flip);
  vframe fr = best.fr;
  fr.ez = v3_scale(fr.ez, sgn);
  fr.ey = v3_scale(fr.ey, sgn);
  fr.ex = v3_select(fr.ex, pca.fr.ex, none);
  fr.ey = v3_select(fr.ey, pca.fr.ey, none);
  fr.ez = v3_select(fr.ez, pca.fr.ez, none);
  return fr;
}

// The fit weights: Gaussian, times the robust ones (§3) when asked.
inline void pj_fit_weights(const vf* w, int k, const vf* plane_rho, const vf* fit_rho, int robust,
                           vf* v) {
  for (int m = 0; m < k; ++m) v[m] = robust ? w[m] * plane_rho[m] * fit_rho[m] : w[m];
}

// One fit with the robust weights; where they leave too few points for the model (§3), the
// Gaussian weights alone. Returns the lanes with a fit.
inline vi pj_robust_fit(const v3* u, const vf* w, int k, const vf* plane_rho, const vf* fit_rho,
                        int robust, vframe fr, int full, vi alive, vf* coef) {
  vf v[PJ_KMAX];
  pj_fit_weights(w, k, plane_rho, fit_rho, robust, v);
  vi ok = pj_fit(u, v, k, fr, full, coef);
  const vi retry = alive & ~ok;
  if (robust && any(retry)) {
    vf again[6];
    const vi ok2 = pj_fit(u, w, k, fr, full, again);
    for (int a = 0; a < 6; ++a) coef[a] = select(coef[a], again[a], retry);
    ok = select(ok, ok2, retry);
  }
  return ok;
}

// What §3 steps 1-5 leave for the lanes.
typedef struct {
  int k;        // neighbourhood size
  vf r;         // r_i
  vframe fr;    // final frame (before the Monge rotation)
  vf coef[6];   // final 4-parameter fit (c, 0, 0, d, e, f), scaled units
  vi jet;       // lanes with a jet
  vi planar;    // lanes with a PCA plane (the fallback where there is no jet)
  PjPlane pca;  // the PCA plane
} PjFit;

// Steps 1-5 (§3 when robust_scale > 0): PCA start (side selection), frame_iterations
// quadric fits each followed by the minimal rotation onto the fit's normal, the final
// Monge fit. u and w are left with the scaled offsets and Gaussian weights.
inline PjFit pj_fit_jet(__global const float4* pos, __global const float4* pos_lo,
                        __global const int* const* rows, __global const int* const* wide_rows,
                        int split, const int* pts, int k, int base, vf wide, int frame_iterations,
                        float robust_scale, v3* u, vf* w) {
  PjFit f;
  f.k = k;
  f.r = pj_load_neighbourhood(pos, pos_lo, rows, wide_rows, split, pts, k, base, wide, u, w);
  const vi has_r = (f.r > 0.0f) & isfinite(f.r);  // else all neighbours coincide
  f.pca = pj_pca(u, w, k);
  f.planar = has_r & f.pca.defined;  // else collinear
  f.fr.ex = v3_select(v3_splat(1.0f, 0.0f, 0.0f), f.pca.fr.ex, has_r);
  f.fr.ey = v3_select(v3_splat(0.0f, 1.0f, 0.0f), f.pca.fr.ey, has_r);
  f.fr.ez = v3_select(v3_splat(0.0f, 0.0f, 1.0f), f.pca.fr.ez, has_r);
  for (int a = 0; a < 6; ++a) f.coef[a] = 0.0f;
  vi alive = f.planar;

  const int robust = robust_scale > 0.0f;
  const vf ros = robust ? f.r / robust_scale : (vf)(0.0f);
  vf plane_rho[PJ_KMAX], fit_rho[PJ_KMAX], coef[6];
  for (int m = 0; m < k; ++m) {
    plane_rho[m] = 1.0f;
    fit_rho[m] = 1.0f;
  }
  vframe fr = robust ? pj_select_side(u, w, k, f.pca, ros, plane_rho) : f.pca.fr;
  for (int it = 0; it < frame_iterations; ++it) {
    // §3: weights w plane_rho fit_rho, fit_rho from the previous fit's residuals (IRLS).
    alive &= pj_robust_fit(u, w, k, plane_rho, fit_rho, robust, fr, 1, alive, coef);
    if (robust)
      for (int m = 0; m < k; ++m) fit_rho[m] = pj_welsch(pj_residual(u[m], fr, coef) * ros);
    // §3: normal normalize(-a, -b, 1) in the current frame, minimal rotation;
    // a, b are slopes, unchanged by the 1/r scaling.
    const v3 nl = v3_normalize(v3_make(-coef[1], -coef[2], (vf)(1.0f)));
    const v3 nz = v3_normalize(
        v3_add(v3_add(v3_scale(fr.ex, nl.x), v3_scale(fr.ey, nl.y)), v3_scale(fr.ez, nl.z)));
    v3 ex = v3_min_rotate(fr.ez, nz, fr.ex);
    ex = v3_normalize(v3_sub(ex, v3_scale(nz, v3_dot(nz, ex))));
    fr.ex = ex;
    fr.ez = nz;
    fr.ey = v3_cross(nz, ex);
  }
  // Step 5 with the same robust weights.
  alive &= pj_robust_fit(u, w, k, plane_rho, fit_rho, robust, fr, 0, alive, coef);
  f.jet = alive;
  f.fr.ex = v3_select(f.fr.ex, fr.ex, alive);
  f.fr.ey = v3_select(f.fr.ey, fr.ey, alive);
  f.fr.ez = v3_select(f.fr.ez, fr.ez, alive);
  for (int a = 0; a < 6; ++a) f.coef[a] = select(f.coef[a], coef[a], alive);
  return f;
}

// Residual n_m of the final fit, world units.
inline vf pj_world_residual(const v3* u, int m, const PjFit* f) {
  return pj_residual(u[m], f->fr, f->coef) * f->r;
}

// The Gaussian-weighted residual energy sum w n^2 of the final fit (world units), and the
// weight sum in *total: §4's quality and §2's noise sample both divide it by the fit's dof.
inline vf pj_residual_energy(const v3* u, const vf* w, const PjFit* f, vf* total) {
  const int k = f->k;
  vf energy = 0.0f, sum = 0.0f;
  for (int m = 0; m < k; ++m) {
    const vf n = pj_world_residual(u, m, f);
    energy += w[m] * n * n;
    sum += w[m];
  }
  *total = sum;
  return energy;
}

// Solves R^T y = v for the upper-triangular R (6 x 6, row-major) that pj_qr_lsq keeps.
inline void pj_solve_rt(const vf* R, const vf* v, vf* y) {
  for (int a = 0; a < 6; ++a) {
    vf t = v[a];
    for (int c = 0; c < a; ++c) t -= R[c * 6 + a] * y[c];
    y[a] = t / R[a * 6 + a];
  }
}

// The plain quadric design of the final frame (Gaussian weights): its QR's R, so that
// A = X^T W X = R^T R. Only R is used below: MGS's Q loses orthogonality in float by
// eps cond(X), R does not. Returns the lanes where the design is not degenerate.
inline vi pj_plain_r(const v3* u, const vf* w, const PjFit* f, vf* R) {
  vf X[6 * PJ_KMAX], b[PJ_KMAX], x[6];
  pj_design(u, w, f->k, f->fr, 1, X, b);
  return pj_qr_lsq(X, b, f->k, 6, R, x);
}

// The row phi_m = (1, x, y, x^2, xy, y^2) of neighbour m in the final frame.
inline void pj_quadric_row(v3 u, const PjFit* f, vf* phi) {
  const vf x = v3_dot(u, f->fr.ex), y = v3_dot(u, f->fr.ey);
  phi[0] = 1.0f;
  phi[1] = x;
  phi[2] = y;
  phi[3] = x * x;
  phi[4] = x * y;
  phi[5] = y * y;
}

// tr(A^-1 B) for A = X^T W X, B = X^T W^2 X of the plain quadric in the final frame (the
// fit's effective number of parameters) = sum_m w_m^2 |R^-T phi_m|^2. -1: degenerate.
inline vf pj_effective_parameters(const v3* u, const vf* w, const PjFit* f) {
  const int k = f->k;
  vf R[36];
  const vi ok = pj_plain_r(u, w, f, R);
  vf tr = 0.0f;
  for (int m = 0; m < k; ++m) {
    vf phi[6], y[6];
    pj_quadric_row(u[m], f, phi);
    pj_solve_rt(R, phi, y);
    vf yy = 0.0f;
    for (int a = 0; a < 6; ++a) yy += y[a] * y[a];
    tr += w[m] * w[m] * yy;
  }
  return select((vf)(-1.0f), tr, ok);
}

// ln of the quality, which is what the device keeps: robust qualities reach exp(-400) at
// creases, far below float's range, and W_ij = q_j exp(-e) only ever needs e - ln q_j.
// Paper (step 7): ln q = -sum w exp(-s_d^2 / n^2). Robust (§4): the residual energy in
// units of what noise sigma_n alone leaves, E = sum w n^2 / (sigma_n^2 dof),
// dof = sum w - tr(A^-1 B); ln q = -max(0, E - 1) / PJ_QUALITY_TAU. Residuals n of the final fit,
// world units, c included; w the Gaussian weights.
inline vf pj_log_quality(const v3* u, const vf* w, const PjFit* f, float sd, int robust_quality,
                         float noise_sigma) {
  if (robust_quality) {
    vf total;
    const vf energy = pj_residual_energy(u, w, f, &total);
    const vf tr = pj_effective_parameters(u, w, f);
    const vf dof = total - tr;
    const vi defined = (tr >= 0.0f) & (dof > 0.0f) & (vi)(noise_sigma > 0.0f ? -1 : 0);
    const vf e = energy / (noise_sigma * noise_sigma * dof);
    const vf undefined = select((vf)(-INFINITY), (vf)(0.0f), energy == 0.0f);
    return select(undefined, -fmax(0.0f, e - 1.0f) / PJ_QUALITY_TAU, defined);
  }
  const float sd2 = sd * sd;
  const int k = f->k;
  vf cost = 0.0f;
  for (int m = 0; m < k; ++m) {
    const vf n = pj_world_residual(u, m, f);
    cost += select((vf)(0.0f), w[m] * exp(-sd2 / (n * n)), n != 0.0f);
  }
  return -cost;
}

// §3 for every point. robust_scale = c_r sigma_n (§3; 0 = Gaussian weights only);
// robust_quality with noise_sigma = max(sigma_n, floor) (§4), else the paper quality.
// §3, "Scale": a row is its row_len entries in `table` and, beyond them, wide_len entries
// in `wide_table`; k = row_len + wide_len. jet_wide[i] (has_wide): the share of point i's
// entries beyond the first row_len in its jet.
__kernel void pj_estimate_jets(__global const float4* pos, __global const float4* pos_lo,
                               __global const int* table, int k, int row_len, int row0,
                               int table_row0, int n_rows, __global const int* wide_table,
                               int wide_len, __global const float* jet_wide, int has_wide, float sd,
                               float robust_scale, int robust_quality, float noise_sigma,
                               int frame_iterations, __global float4* origin_out,
                               __global float4* normal_out, __global float8* gamma_out,
                               __global int* flags_out, __global int* counters) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W];
  __global const int* rows[PJ_W];
  const int lanes = pj_lanes(table, row_len, row0, table_row0, n_rows, pts, rows);
  __global const int* wide_rows[PJ_W];
  pj_lanes(wide_table, wide_len, row0, table_row0, n_rows, pts, wide_rows);
  float shares[PJ_W];
  for (int l = 0; l < PJ_W; ++l) shares[l] = has_wide ? jet_wide[pts[l]] : 0.0f;

  v3 u[PJ_KMAX];
  vf w[PJ_KMAX];
  PjFit f = pj_fit_jet(pos, pos_lo, rows, wide_rows, row_len, pts, k, row_len, pj_vload(0, shares),
                       frame_iterations, robust_scale, u, w);

  // §3: origin moves along the normal by c; Gamma = 1/2 Hessian, world units:
  // d x^2 + e x y + f y^2 = t^T Gamma t with t = x e_x + y e_y.
  const vf log_q = pj_log_quality(u, w, &f, sd, robust_quality, noise_sigma);
  const vf c = f.coef[0] * f.r, inv_r = 1.0f / f.r;
  vsym gamma = vsym_zero();
  gamma = vsym_add_outer(gamma, f.fr.ex, f.coef[3] * inv_r);
  gamma = vsym_add_outer(gamma, f.fr.ey, f.coef[5] * inv_r);
  gamma = vsym_add_pair(gamma, f.fr.ex, f.fr.ey, 0.5f * f.coef[4] * inv_r);
  const vi ok = f.jet & ~isnan(log_q) & isfinite(c) & isfinite(gamma.xx) & isfinite(gamma.xy) &
                isfinite(gamma.xz) & isfinite(gamma.yy) & isfinite(gamma.yz) & isfinite(gamma.zz);
  // Degenerate with a plane (§3): p_i moved onto its PCA plane, zero curvature;
  // without one: kept, any unit normal.
  const vi plane = ~ok & f.planar;
  const v3 normal = v3_select(f.fr.ez, f.pca.fr.ez, plane);
  const vf plane_c = v3_dot(f.pca.c, f.pca.fr.ez) * f.r;
  const vf offset = select(select((vf)(0.0f), plane_c, plane), c, ok);
  const vf lq = select((vf)(-INFINITY), log_q, ok);

  float nx[PJ_W], ny[PJ_W], nz[PJ_W], off[PJ_W], q[PJ_W], g[6][PJ_W];
  int good[PJ_W];
  pj_vstore(normal.x, 0, nx);
  pj_vstore(normal.y, 0, ny);
  pj_vstore(normal.z, 0, nz);
  pj_vstore(offset, 0, off);
  pj_vstore(lq, 0, q);
  const vf zero = 0.0f;
  pj_vstore(select(zero, gamma.xx, ok), 0, g[0]);
  pj_vstore(select(zero, gamma.xy, ok), 0, g[1]);
  pj_vstore(select(zero, gamma.xz, ok), 0, g[2]);
  pj_vstore(select(zero, gamma.yy, ok), 0, g[3]);
  pj_vstore(select(zero, gamma.yz, ok), 0, g[4]);
  pj_vstore(select(zero, gamma.zz, ok), 0, g[5]);
  pj_vstore(ok, 0, good);
  int degenerate = 0;
  for (int l = 0; l < lanes; ++l) {
    const int i = pts[l];
    const float3 n = (float3)(nx[l], ny[l], nz[l]);
    origin_out[i] = (float4)(pos[i].xyz + off[l] * n, off[l]);
    normal_out[i] = (float4)(n, q[l]);
    gamma_out[i] = (float8)(g[0][l], g[1][l], g[2][l], g[3][l], g[4][l], g[5][l], 0.0f, 0.0f);
    flags_out[i] = good[l] ? 0 : PJ_FLAG_DEGENERATE;
    degenerate += good[l] ? 0 : 1;
  }
  if (degenerate > 0) atomic_add(&counters[0], degenerate);
}

// §2 (the reference's noise_sample), from R of the plain quadric in the final frame
// (pj_plain_r): s^2 = energy / dof, the Gaussian-weighted residual energy sum w n^2 of
// the final fit (world units) over dof = sum w - tr(A^-1 B), A = X^T W X, B = X^T W^2 X
// (the numbers of pj_log_quality's §4 normaliser; tr as pj_effective_parameters sums it,
// from the R at hand), unbiased for sigma^2. s^2 is close to sigma^2 chi2_nu / nu,
// nu = dof^2 / tr(M^2) (Satterthwaite), tr(M^2) = sum w^2 - 2 tr(A^-1 C) + tr((A^-1 B)^2),
// C = X^T W^3 X; with y_m = R^-T phi_m: tr(A^-1 B) = sum w^2 |y|^2, tr(A^-1 C) =
// sum w^3 |y|^2, and A^-1 B ~ S = sum w^2 y y^T (R^-T B R^-1), tr(S^2) = |S|_F^2.
// Returns s / sqrt(h^3 seen): h^3 the Wilson-Hilferty median (1 - 2 / (9 nu))^3, seen the
// k-NN selection's 1 - PJ_NOISE_SELECTION (s / r_i)^2 (at least 1 - PJ_NOISE_MAX_UNSEEN);
// r in world units. -1: none.
inline vf pj_noise_sample(const v3* u, const vf* w, const PjFit* f, const vf* R) {
  const int k = f->k;
  vf S[21];
  for (int a = 0; a < 21; ++a) S[a] = 0.0f;
  vf total;
  const vf energy = pj_residual_energy(u, w, f, &total);
  vf w2 = 0.0f, tr = 0.0f, trc = 0.0f;
  for (int m = 0; m < k; ++m) {
    vf phi[6], y[6];
    pj_quadric_row(u[m], f, phi);
    pj_solve_rt(R, phi, y);
    const vf ww = w[m] * w[m];
    vf yy = 0.0f;
    for (int a = 0; a < 6; ++a) yy += y[a] * y[a];
    w2 += ww;
    tr += ww * yy;
    trc += ww * w[m] * yy;
    int idx = 0;
    for (int a = 0; a < 6; ++a)
      for (int b = a; b < 6; ++b) S[idx++] += ww * y[a] * y[b];
  }
  const vf dof = total - tr;
  vf trs2 = 0.0f;
  int idx = 0;
  for (int a = 0; a < 6; ++a)
    for (int b = a; b < 6; ++b, ++idx) trs2 += (a == b ? 1.0f : 2.0f) * S[idx] * S[idx];
  const vf trm2 = w2 - 2.0f * trc + trs2;
  const vf nu = select(dof, dof * dof / trm2, trm2 > 0.0f);
  const vf h = 1.0f - 2.0f / (9.0f * nu);
  const vf s2 = energy / dof;
  const vf seen = fmax(1.0f - PJ_NOISE_MAX_UNSEEN, 1.0f - PJ_NOISE_SELECTION * s2 / (f->r * f->r));
  const vi ok = (dof > 0.0f) & isfinite(energy) & (h > 0.0f);
  return select((vf)(-1.0f), sqrt(s2 / (h * h * h * seen)), ok);
}

// §2, per point of the plain jet, out[2i] and out[2i + 1] (-1: no sample; both together):
//  - residual: sqrt(energy / dof), calibrated so that its median over points is sigma_n
//    (pj_noise_sample), for §3 and §4;
//  - offset: |c| over the standard deviation factor of its own residual (leverage):
//    Var(r_0) = sigma^2 (1 - 2 [A^-1]_00 + e_0^T A^-1 B A^-1 e_0), the unit of the
//    filters' range widths.
__kernel void pj_noise_samples(__global const float4* pos, __global const float4* pos_lo,
                               __global const int* table, int k, int row0, int table_row0,
                               int n_rows, int frame_iterations, __global float* out) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W];
  __global const int* rows[PJ_W];
  const int lanes = pj_lanes(table, k, row0, table_row0, n_rows, pts, rows);
  v3 u[PJ_KMAX];
  vf w[PJ_KMAX];
  PjFit f = pj_fit_jet(pos, pos_lo, rows, rows, k, pts, k, k, 0.0f, frame_iterations, 0.0f, u, w);
  vf R[36];
  const vi ok = f.jet & pj_plain_r(u, w, &f, R);
  // z = A^-1 e_0 = R^-1 R^-T e_0; [A^-1]_00 = z_0, e_0^T A^-1 B A^-1 e_0 = sum w^2 (phi.z)^2.
  vf e0[6], y[6], z[6];
  for (int a = 0; a < 6; ++a) e0[a] = a == 0 ? 1.0f : 0.0f;
  pj_solve_rt(R, e0, y);
  for (int a = 5; a >= 0; --a) {  // R z = y
    vf t = y[a];
    for (int c = a + 1; c < 6; ++c) t -= R[a * 6 + c] * z[c];
    z[a] = t / R[a * 6 + a];
  }
  vf zbz = 0.0f;
  for (int m = 0; m < k; ++m) {
    vf phi[6];
    pj_quadric_row(u[m], &f, phi);
    vf pz = 0.0f;
    for (int a = 0; a < 6; ++a) pz += phi[a] * z[a];
    zbz += w[m] * w[m] * pz * pz;
  }
  const vf factor = 1.0f - 2.0f * z[0] + zbz;
  const vi has_offset = ok & (factor > 0.0f);
  const vf offset = select((vf)(-1.0f), fabs(f.coef[0] * f.r) / sqrt(factor), has_offset);
  const vf residual = select((vf)(-1.0f), pj_noise_sample(u, w, &f, R), has_offset);
  const vi both = (offset >= 0.0f) & (residual >= 0.0f);
  float so[PJ_W], sr[PJ_W];
  pj_vstore(select((vf)(-1.0f), offset, both), 0, so);
  pj_vstore(select((vf)(-1.0f), residual, both), 0, sr);
  for (int l = 0; l < lanes; ++l) {
    out[2 * pts[l]] = sr[l];
    out[2 * pts[l] + 1] = so[l];
  }
}

// §3, "Scale" (the reference's select_jet_scales): the plain jet of each point's whole
// row (row_len entries in `table`, wide_len in `wide_table`, k in all) and its residual energy per
// degree of freedom, s^2 = energy / (sum w - tr(A^-1 B)); jet_wide[i] = clamp((PJ_SCALE_FIT_HIGH -
// s^2 / sigma^2) / (PJ_SCALE_FIT_HIGH - PJ_SCALE_FIT_LOW), 0, 1), sigma^2 = `variance` (world
// units). wide[0] counts the points with a share above 0.
__kernel void pj_select_scales(__global const float4* pos, __global const float4* pos_lo,
                               __global const int* table, int k, int row_len, int row0,
                               int table_row0, int n_rows, __global const int* wide_table,
                               int wide_len, int frame_iterations, float variance,
                               __global float* jet_wide, __global int* wide) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W];
  __global const int* rows[PJ_W];
  __global const int* wide_rows[PJ_W];
  const int lanes = pj_lanes(table, row_len, row0, table_row0, n_rows, pts, rows);
  pj_lanes(wide_table, wide_len, row0, table_row0, n_rows, pts, wide_rows);
  v3 u[PJ_KMAX];
  vf w[PJ_KMAX];
  PjFit f = pj_fit_jet(pos, pos_lo, rows, wide_rows, row_len, pts, k, k, 0.0f, frame_iterations,
                       0.0f, u, w);
  vf total;
  const vf energy = pj_residual_energy(u, w, &f, &total);
  const vf tr = pj_effective_parameters(u, w, &f);
  const vf dof = total - tr;
  const vi defined = f.jet & (tr >= 0.0f) & (dof > 0.0f) & isfinite(energy);
  const vf t =
      (PJ_SCALE_FIT_HIGH - energy / (dof * variance)) / (PJ_SCALE_FIT_HIGH - PJ_SCALE_FIT_LOW);
  float share[PJ_W];
  pj_vstore(select((vf)(0.0f), clamp(t, 0.0f, 1.0f), defined), 0, share);
  int count = 0;
  for (int l = 0; l < lanes; ++l) {
    jet_wide[pts[l]] = share[l];
    count += share[l] > 0.0f ? 1 : 0;
  }
  if (count > 0) atomic_add(&wide[0], count);
}

// Principal curvatures and direction of every jet, for reading results back (§13).
__kernel void pj_jet_principal(__global const float4* normal, __global const float8* gamma, int n,
                               __global float4* out) {
  if ((int)get_global_id(0) * PJ_W >= n) return;
  int pts[PJ_W];
  const int lanes = pj_point_lanes(n, pts);
  const v3 nz = pj_gather3(normal, pts);
  v3 bx, by, e1;
  pj_complete_frame_v(nz, &bx, &by);
  vf k1, k2;
  pj_principal_v(pj_gather_sym(gamma, pts), bx, by, &k1, &k2, &e1);
  float a[PJ_W], b[PJ_W], x[PJ_W], y[PJ_W], z[PJ_W];
  pj_vstore(k1, 0, a);
  pj_vstore(k2, 0, b);
  pj_vstore(e1.x, 0, x);
  pj_vstore(e1.y, 0, y);
  pj_vstore(e1.z, 0, z);
  for (int l = 0; l < lanes; ++l) {
    out[2 * pts[l]] = (float4)(a[l], b[l], 0.0f, 0.0f);
    out[2 * pts[l] + 1] = (float4)(x[l], y[l], z[l], 0.0f);
  }
}
