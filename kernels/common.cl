// Device-side math shared by every pointjet kernel family (prepended to jets.cl and
// filters.cl at build time). Portable OpenCL C 1.2, float only, no extensions.
//
// A jet lives on the device as
//   origin : float4 (xyz = o, w = offset c of §3)
//   normal : float4 (xyz = e_z, w = ln quality: robust qualities go far below float's
//            range, and every weight needs only e - ln q_j; -inf for q = 0)
//   gamma  : float8 (Gamma of §6, symmetric: g00 g01 g02 g11 g12 g22, 0, 0)
// Gamma carries k1, k2, e_x and e_y: every filter works on it directly, since
// h_j(x, y) = t^T Gamma t and grad h = 2 Gamma t for t the tangential part of p - o.
// The neighbourhood size k is a kernel argument (every table row holds k entries, the
// point first); PJ_KMAX, a build option, bounds it and sizes the private arrays. The host
// builds one program for every k up to a bucket (kernel_k_max), so a new k compiles
// nothing.
#ifndef PJ_KMAX
#error "build with -DPJ_KMAX=<largest neighbourhood size>"
#endif

// Per-point flags of a pass (the bits of pointjet::PointFlag, include/pointjet/backend.hpp).
#define PJ_FLAG_DEGENERATE 1
#define PJ_FLAG_KEPT_INPUT 2
#define PJ_FLAG_MISSED_RAY 4

// ---- lanes: PJ_W points per work-item ----
// PoCL runs the work-items of a work-group as a loop and vectorises that loop only when
// the kernel body has no inner loops, which every pointjet kernel is made of. So the
// heavy kernels carry PJ_W points per work-item, one per lane of a floatW vector: every
// operation is one SIMD instruction on a CPU (a GPU runs narrow vectors as well; the
// host picks PJ_W per device, see jet_lanes). Branches become lane masks (intW, -1 =
// true, as vector comparisons give them) and `select`. One-point helpers below are the
// lane versions read at lane 0: on a CPU a vector operation costs what a scalar one does.
#ifndef PJ_W
#error "build with -DPJ_W=<points per work-item>"
#endif
#if PJ_W == 2
typedef float2 vf;
typedef int2 vi;
#define pj_vload vload2
#define pj_vstore vstore2
#elif PJ_W == 4
typedef float4 vf;
typedef int4 vi;
#define pj_vload vload4
#define pj_vstore vstore4
#elif PJ_W == 8
typedef float8 vf;
typedef int8 vi;
#define pj_vload vload8
#define pj_vstore vstore8
#elif PJ_W == 16
typedef float16 vf;
typedef int16 vi;
#define pj_vload vload16
#define pj_vstore vstore16
#else
#error "build with -DPJ_W=2, 4, 8 or 16 (points per work-item)"
#endif

#define PJ_ALL ((vi)(-1))

// ---- 3-vectors and symmetric 3x3 tensors of PJ_W lanes ----
typedef struct {
  vf x, y, z;
} v3;

typedef struct {
  vf xx, xy, xz, yy, yz, zz;
} vsym;

inline v3 v3_make(vf x, vf y, vf z) {
  v3 r;
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
}
inline v3 v3_splat(float x, float y, float z) { return v3_make((vf)(x), (vf)(y), (vf)(z)); }
inline v3 v3_add(v3 a, v3 b) { return v3_make(a.x + b.x, a.y + b.y, a.z + b.z); }
inline v3 v3_sub(v3 a, v3 b) { return v3_make(a.x - b.x, a.y - b.y, a.z - b.z); }
inline v3 v3_scale(v3 a, vf s) { return v3_make(a.x * s, a.y * s, a.z * s); }
inline vf v3_dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline v3 v3_cross(v3 a, v3 b) {
  return v3_make(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
inline v3 v3_normalize(v3 a) { return v3_scale(a, rsqrt(v3_dot(a, a))); }
// b where m, else a (as select).
inline v3 v3_select(v3 a, v3 b, vi m) {
  return v3_make(select(a.x, b.x, m), select(a.y, b.y, m), select(a.z, b.z, m));
}

inline vsym vsym_zero(void) {
  vsym g;
  g.xx = g.xy = g.xz = g.yy = g.yz = g.zz = (vf)(0.0f);
  return g;
}
// g + s a a^T
inline vsym vsym_add_outer(vsym g, v3 a, vf s) {
  const v3 sa = v3_scale(a, s);
  g.xx += sa.x * a.x;
  g.xy += sa.x * a.y;
  g.xz += sa.x * a.z;
  g.yy += sa.y * a.y;
  g.yz += sa.y * a.z;
  g.zz += sa.z * a.z;
  return g;
}
// g + s (a b^T + b a^T)
inline vsym vsym_add_pair(vsym g, v3 a, v3 b, vf s) {
  g.xx += 2.0f * s * a.x * b.x;
  g.xy += s * (a.x * b.y + a.y * b.x);
  g.xz += s * (a.x * b.z + a.z * b.x);
  g.yy += 2.0f * s * a.y * b.y;
  g.yz += s * (a.y * b.z + a.z * b.y);
  g.zz += 2.0f * s * a.z * b.z;
  return g;
}

// The points of a work-item's lanes: `first` + lane, the lanes past the last row repeat it
// (they compute, nothing of theirs is stored).
inline int pj_lane_point(int first, int last, int lane) { return min(first + lane, last); }

// The lanes of a work-item: their points and table rows; returns how many are real.
inline int pj_lanes(__global const int* table, int row_len, int row0, int table_row0, int n_rows,
                    int* pts, __global const int** rows) {
  const int first = (int)get_global_id(0) * PJ_W;
  for (int l = 0; l < PJ_W; ++l) {
    pts[l] = row0 + pj_lane_point(first, n_rows - 1, l);
    rows[l] = table + (size_t)(pts[l] - table_row0) * row_len;
  }
  return min(PJ_W, n_rows - first);
}

// The points of a work-item of a kernel over points 0 .. n - 1 (no table); returns how
// many lanes are real.
inline int pj_point_lanes(int n, int* pts) {
  const int first = (int)get_global_id(0) * PJ_W;
  for (int l = 0; l < PJ_W; ++l) pts[l] = pj_lane_point(first, n - 1, l);
  return min(PJ_W, n - first);
}

// Lane l of a per-point float4 array at idx[l]: xyz, and w in *w.
inline v3 pj_gather3w(__global const float4* a, const int* idx, vf* w) {
  float x[PJ_W], y[PJ_W], z[PJ_W], t[PJ_W];
  for (int l = 0; l < PJ_W; ++l) {
    const float4 v = a[idx[l]];
    x[l] = v.x;
    y[l] = v.y;
    z[l] = v.z;
    t[l] = v.w;
  }
  *w = pj_vload(0, t);
  return v3_make(pj_vload(0, x), pj_vload(0, y), pj_vload(0, z));
}
inline v3 pj_gather3(__global const float4* a, const int* idx) {
  vf w;  // unused: the compiler drops its loads
  return pj_gather3w(a, idx, &w);
}
inline vf pj_gather_w(__global const float4* a, const int* idx) {
  float x[PJ_W];
  for (int l = 0; l < PJ_W; ++l) x[l] = a[idx[l]].w;
  return pj_vload(0, x);
}
// Lane l of the tensors at idx[l].
inline vsym pj_gather_sym(__global const float8* a, const int* idx) {
  float g[6][PJ_W];
  for (int l = 0; l < PJ_W; ++l) {
    const float8 v = a[idx[l]];
    g[0][l] = v.s0;
    g[1][l] = v.s1;
    g[2][l] = v.s2;
    g[3][l] = v.s3;
    g[4][l] = v.s4;
    g[5][l] = v.s5;
  }
  vsym s;
  s.xx = pj_vload(0, g[0]);
  s.xy = pj_vload(0, g[1]);
  s.xz = pj_vload(0, g[2]);
  s.yy = pj_vload(0, g[3]);
  s.yz = pj_vload(0, g[4]);
  s.zz = pj_vload(0, g[5]);
  return s;
}
// The table entries m of the lanes' rows.
inline void pj_lane_column(__global const int* const* rows, int m, int* idx) {
  for (int l = 0; l < PJ_W; ++l) idx[l] = rows[l][m];
}
inline v3 vsym_mul(vsym g, v3 v) {
  return v3_make(g.xx * v.x + g.xy * v.y + g.xz * v.z, g.xy * v.x + g.yy * v.y + g.yz * v.z,
                 g.xz * v.x + g.yz * v.y + g.zz * v.z);
}
inline vf vsym_norm2(vsym g) {
  return g.xx * g.xx + g.yy * g.yy + g.zz * g.zz + 2.0f * (g.xy * g.xy + g.xz * g.xz + g.yz * g.yz);
}
inline v3 v3_from(float3 a) { return v3_splat(a.x, a.y, a.z); }

// ---- symmetric 3x3 tensors as float8 ----
// ||G||_F^2 with the off-diagonal entries counted twice.
inline float pj_sym_norm2(float8 g) {
  return g.s0 * g.s0 + g.s3 * g.s3 + g.s5 * g.s5 + 2.0f * (g.s1 * g.s1 + g.s2 * g.s2 + g.s4 * g.s4);
}

inline vsym vsym_scale(vsym g, vf s) {
  g.xx *= s;
  g.xy *= s;
  g.xz *= s;
  g.yy *= s;
  g.yz *= s;
  g.zz *= s;
  return g;
}

// ---- frames ----
// Any right-handed orthonormal (e_x, e_y) completing the unit normal n.
inline void pj_complete_frame_v(v3 n, v3* ex, v3* ey) {
  // The axis least aligned with n gives a well-conditioned cross product.
  const vi use_x = fabs(n.x) < 0.6f, use_y = ~use_x & (fabs(n.y) < 0.6f);
  const vf ax = select((vf)(0.0f), (vf)(1.0f), use_x), ay = select((vf)(0.0f), (vf)(1.0f), use_y);
  const v3 a = v3_make(ax, ay, 1.0f - ax - ay);
  const v3 x = v3_normalize(v3_sub(a, v3_scale(n, v3_dot(a, n))));
  *ex = x;
  *ey = v3_cross(n, x);
}
// §6 re-projection of symmetric G onto the plane orthogonal to unit n, in the basis
// (bx, by) of that plane: the eigenvalues of the 2x2 T are 1/2 k1 >= 1/2 k2 and *ex is the
// eigenvector of k1 (closed form; atan2 stays stable when the eigenvalues are close).
inline void pj_principal_v(vsym g, v3 bx, v3 by, vf* k1, vf* k2, v3* ex) {
  const vf a = v3_dot(bx, vsym_mul(g, bx));
  const vf b = v3_dot(bx, vsym_mul(g, by));
  const vf c = v3_dot(by, vsym_mul(g, by));
  const vf mean = 0.5f * (a + c);
  const vf radius = hypot(0.5f * (a - c), b);
  const vf phi = 0.5f * atan2(2.0f * b, a - c);
  *ex = v3_normalize(v3_add(v3_scale(bx, cos(phi)), v3_scale(by, sin(phi))));
  *k1 = 2.0f * (mean + radius);
  *k2 = 2.0f * (mean - radius);
}
// T = P G P with P = I - n n^T: the tensor re-projected onto n, kept as a tensor (its
// eigen-decomposition in the plane rebuilds exactly this matrix):
// Gamma = 1/2 k1 e_x e_x^T + 1/2 k2 e_y e_y^T (§6).
inline vsym pj_reproject_v(vsym g, v3 n) {
  v3 bx, by, e1;
  pj_complete_frame_v(n, &bx, &by);
  vf k1, k2;
  pj_principal_v(g, bx, by, &k1, &k2, &e1);
  return vsym_add_outer(vsym_add_outer(vsym_zero(), e1, 0.5f * k1), v3_cross(n, e1), 0.5f * k2);
}
// ---- the stable quadratic (§8, non-drifting) ----
// Smallest-|t| real root of A t^2 + B t + C = 0 in *t, in the lanes of the returned mask
// (the others have none).
inline vi pj_smallest_root_v(vf A, vf B, vf C, vf* t) {
  // A flat jet: the linear root is exact.
  const vi flat = (B != 0.0f) & (fabs(A * C) <= 1e-9f * B * B);
  const vf disc = B * B - 4.0f * A * C;
  const vf q = -0.5f * (B + copysign(sqrt(disc), B));
  const vf r1 = q / A, r2 = C / q;
  const vf tq = select(r2, r1, fabs(r1) < fabs(r2));
  const vi real = (disc >= 0.0f) & ~isinf(disc);
  // Neither flat nor linear: the stable quadratic (q = 0: t = 0).
  vf root = select(tq, (vf)(0.0f), q == 0.0f);
  vi hit = real & ((q == 0.0f) | isfinite(tq));
  // A = 0 and not flat: only C = 0 has a root, t = 0.
  root = select(root, (vf)(0.0f), A == 0.0f);
  hit = select(hit, C == 0.0f, A == 0.0f);
  *t = select(root, -C / B, flat);
  return flat | hit;
}

// ---- angles ----
// atan(x) for x >= 0 to float precision (Cephes atanf: reduction to |t| <= tan(pi/8), then
// a degree-9 odd polynomial). PoCL's atan2 costs two thirds of a normal-filter round;
// this one is a division and a few multiply-adds, and vectorises.
inline vf pj_atan_pos_v(vf x) {
  const vi big = x > 2.414213562373095f, mid = x > 0.4142135623730950f;
  const vf t = select(select(x, (x - 1.0f) / (x + 1.0f), mid), -1.0f / x, big);
  const vf y0 = select(select((vf)(0.0f), (vf)(M_PI_4_F), mid), (vf)(M_PI_2_F), big);
  const vf z = t * t;
  return y0 + ((((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
                3.33329491539e-1f) *
                   z * t +
               t);
}

// The angle between unit vectors a and b, in [0, pi]: atan2(|a x b|, a . b), accurate for
// small angles (unlike acos).
inline vf pj_angle_v(v3 a, v3 b) {
  const v3 x = v3_cross(a, b);
  const vf s = sqrt(v3_dot(x, x)), c = v3_dot(a, b);
  const vf ac = fabs(c);
  const vf t = pj_atan_pos_v(s / select(ac, (vf)(1.0f), ac == 0.0f));
  return select(select((vf)(M_PI_2_F), M_PI_F - t, c < 0.0f), t, c > 0.0f);
}
inline float pj_angle(float3 a, float3 b) { return pj_angle_v(v3_from(a), v3_from(b)).s0; }

// ---- a jet seen from a receiving normal (§3, orientation) ----
// Flipping e_z negates Gamma; the aligned jet's k1' = -k2, k2' = -k1 follow from it.
inline float pj_align_sign(float3 nj, float3 ni) { return dot(nj, ni) < 0.0f ? -1.0f : 1.0f; }
