// Device-side math shared by every pointjet kernel family (prepended to jets.cl and
// filters.cl at build time). Portable OpenCL C 1.2, float only, no extensions.
//
// A jet lives on the device as
//   origin : float4 (xyz = o, w = offset c of SPEC 1.6)
//   normal : float4 (xyz = e_z, w = ln quality: robust qualities go far below float's
//            range, and every weight needs only e - ln q_j; -inf for q = 0)
//   gamma  : float8 (Gamma of SPEC 2, symmetric: g00 g01 g02 g11 g12 g22, 0, 0)
// Gamma carries k1, k2, e_x and e_y: every filter works on it directly, since
// h_j(x, y) = t^T Gamma t and grad h = 2 Gamma t for t the tangential part of p - o.
#ifndef PJ_K
#error "build with -DPJ_K=<neighbourhood size>"
#endif

#define PJ_FLAG_DEGENERATE 1

// ---- symmetric 3x3 tensors as float8 ----
inline float8 pj_gamma_zero(void) { return (float8)(0.0f); }

inline float8 pj_outer_sym(float3 a, float s) {
  return (float8)(s * a.x * a.x, s * a.x * a.y, s * a.x * a.z, s * a.y * a.y, s * a.y * a.z,
                  s * a.z * a.z, 0.0f, 0.0f);
}

// Gamma = 1/2 k1 e_x e_x^T + 1/2 k2 e_y e_y^T (SPEC 2).
inline float8 pj_gamma_from(float k1, float k2, float3 ex, float3 ey) {
  return pj_outer_sym(ex, 0.5f * k1) + pj_outer_sym(ey, 0.5f * k2);
}

inline float3 pj_sym_mul(float8 g, float3 v) {
  return (float3)(g.s0 * v.x + g.s1 * v.y + g.s2 * v.z, g.s1 * v.x + g.s3 * v.y + g.s4 * v.z,
                  g.s2 * v.x + g.s4 * v.y + g.s5 * v.z);
}

inline float pj_sym_quad(float8 g, float3 v) { return dot(v, pj_sym_mul(g, v)); }

// ||G||_F^2 with the off-diagonal entries counted twice.
inline float pj_sym_norm2(float8 g) {
  return g.s0 * g.s0 + g.s3 * g.s3 + g.s5 * g.s5 +
         2.0f * (g.s1 * g.s1 + g.s2 * g.s2 + g.s4 * g.s4);
}

// ---- frames ----
// Any right-handed orthonormal (e_x, e_y) completing the unit normal n.
inline void pj_complete_frame(float3 n, float3* ex, float3* ey) {
  // The axis least aligned with n gives a well-conditioned cross product.
  float3 a = fabs(n.x) < 0.6f ? (float3)(1.0f, 0.0f, 0.0f)
                              : (fabs(n.y) < 0.6f ? (float3)(0.0f, 1.0f, 0.0f)
                                                  : (float3)(0.0f, 0.0f, 1.0f));
  float3 x = normalize(a - n * dot(a, n));
  *ex = x;
  *ey = cross(n, x);
}

// SPEC 2 re-projection of symmetric G onto the plane orthogonal to unit n, in the basis
// (bx, by) of that plane: the eigenvalues of the 2x2 T are 1/2 k1 >= 1/2 k2 and *ex is the
// eigenvector of k1 (closed form; atan2 stays stable when the eigenvalues are close).
inline void pj_principal(float8 g, float3 n, float3 bx, float3 by, float* k1, float* k2,
                         float3* ex) {
  float a = pj_sym_quad(g, bx);
  float b = dot(bx, pj_sym_mul(g, by));
  float c = pj_sym_quad(g, by);
  float mean = 0.5f * (a + c);
  float radius = hypot(0.5f * (a - c), b);
  float phi = 0.5f * atan2(2.0f * b, a - c);
  *ex = normalize(cos(phi) * bx + sin(phi) * by);
  *k1 = 2.0f * (mean + radius);
  *k2 = 2.0f * (mean - radius);
}

// T = P G P with P = I - n n^T: the tensor re-projected onto n, kept as a tensor (its
// eigen-decomposition in the plane rebuilds exactly this matrix).
inline float8 pj_reproject(float8 g, float3 n) {
  float3 ex, ey;
  pj_complete_frame(n, &ex, &ey);
  float k1, k2;
  float3 e1;
  pj_principal(g, n, ex, ey, &k1, &k2, &e1);
  return pj_gamma_from(k1, k2, e1, cross(n, e1));
}

// ---- the stable quadratic (SPEC 4, non-drifting) ----
// Smallest-|t| real root of A t^2 + B t + C = 0; 0 when there is none.
inline int pj_smallest_root(float A, float B, float C, float* t) {
  if (B != 0.0f && fabs(A * C) <= 1e-9f * B * B) {  // flat jet: the linear root is exact
    *t = -C / B;
    return 1;
  }
  if (A == 0.0f) {
    if (C == 0.0f) { *t = 0.0f; return 1; }
    return 0;
  }
  float disc = B * B - 4.0f * A * C;
  if (!(disc >= 0.0f) || isinf(disc)) return 0;
  float q = -0.5f * (B + copysign(sqrt(disc), B));
  if (q == 0.0f) { *t = 0.0f; return 1; }
  float r1 = q / A, r2 = C / q;
  *t = fabs(r1) < fabs(r2) ? r1 : r2;
  return isfinite(*t) ? 1 : 0;
}

// ---- angles ----
// atan(x) for x >= 0 to float precision (Cephes atanf: reduction to |t| <= tan(pi/8), then
// a degree-9 odd polynomial). PoCL's atan2 costs two thirds of a normal-filter round;
// this one is a division and a few multiply-adds, and vectorises.
inline float pj_atan_pos(float x) {
  const int big = x > 2.414213562373095f, mid = x > 0.4142135623730950f;
  const float t = big ? -1.0f / x : (mid ? (x - 1.0f) / (x + 1.0f) : x);
  const float y0 = big ? M_PI_2_F : (mid ? M_PI_4_F : 0.0f);
  const float z = t * t;
  return y0 + ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                3.33329491539e-1f) * z * t + t);
}

// The angle between unit vectors a and b, in [0, pi]: atan2(|a x b|, a . b), accurate for
// small angles (unlike acos).
inline float pj_angle(float3 a, float3 b) {
  const float s = length(cross(a, b)), c = dot(a, b);
  if (c > 0.0f) return pj_atan_pos(s / c);
  if (c < 0.0f) return M_PI_F - pj_atan_pos(s / -c);
  return M_PI_2_F;
}

// ---- a jet seen from a receiving normal (SPEC 1, orientation) ----
// Flipping e_z negates Gamma; the aligned jet's k1' = -k2, k2' = -k1 follow from it.
inline float pj_align_sign(float3 nj, float3 ni) { return dot(nj, ni) < 0.0f ? -1.0f : 1.0f; }
