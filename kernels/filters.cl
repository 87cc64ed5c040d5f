// §7-6 (and §7-§9): the bilateral filters with jet predictors, one gather kernel per
// stage over the neighbour table, double-buffered (each reads the previous stage's
// buffers and writes new ones). Port of src/reference/filters.cpp, function by function.
//
// Weights, §7 and 6: W_ij = q_j exp(-(spatial + range + shock)). The exponents are
// summed, ln q_j (what the device stores) joins them, and the smallest exponent of the
// neighbourhood is taken out before the one exp, as the reference path does: the
// normalised result is unchanged and never underflows, however far every predictor lies.
// A sum is empty (the point keeps its input, §13) only when no exponent is finite: every
// quality 0 or every ray missed.
//
// Shared weight arguments (WEIGHT_ARGS):
//   spatial_scale, spatial_by_ri: spatial exponent d^2 * spatial_scale, divided by r_i^2
//     when spatial_by_ri (robust §7: 1 / (2 sigma_f^2)); paper: 1 / (k sigma_f s_d^2).
//   shock_scale: s0 s_d^2 (§11: exponent s0 tr(Gamma_j^2) s_d^2), 0 = off.
//   use_quality: q_j in W_ij.
// Range terms are coef * raw^2 (paper: delta = raw * scale, delta^2 / sigma_g; robust
// §7: (raw / width)^2 / 2): the host folds each into one coefficient.

// No finite exponent in the lane: nothing to average.
inline vi pj_empty_sum_v(vf emin) { return ~(emin < INFINITY); }

// The normal filters' sum is empty also when its length vanishes (opposite predictors).
inline vi pj_normal_sum_empty_v(vf emin, vf len) { return pj_empty_sum_v(emin) | ~(len > 0.0f); }

#define WEIGHT_ARGS float spatial_scale, int spatial_by_ri, float shock_scale, int use_quality

inline vf pj_spatial_v(vf d2, vf ri, float spatial_scale, int spatial_by_ri) {
  if (!spatial_by_ri) return d2 * spatial_scale;
  return select((vf)(0.0f), d2 * spatial_scale / (ri * ri), ri > 0.0f);
}

// -ln q_j (+inf for q_j = 0: no say), plus the shock term of jet j (g2 = ||Gamma_j||^2).
inline vf pj_jet_exponent_v(vf log_q, vf g2, float shock_scale, int use_quality) {
  const vf e = shock_scale > 0.0f ? shock_scale * g2 : (vf)(0.0f);
  return use_quality ? e - log_q : e;
}

// The smallest exponent of the neighbourhood, per lane.
inline vf pj_min_exponent_v(const vf* e, int k) {
  vf m = INFINITY;
  for (int t = 0; t < k; ++t) m = fmin(m, e[t]);
  return m;
}

// The aligned jet's sign: -1 in the lanes where n_j points away from n_i.
inline vf pj_align_sign_v(v3 nj, v3 ni) {
  return select((vf)(1.0f), (vf)(-1.0f), v3_dot(nj, ni) < 0.0f);
}

// How many of the work-item's real lanes have m set.
inline int pj_count_lanes(vi m, int lanes) {
  int flags[PJ_W];
  pj_vstore(m, 0, flags);
  int n = 0;
  for (int l = 0; l < lanes; ++l) n += flags[l] != 0;
  return n;
}

// Sets `bit` in the flags of the real lanes where m is set.
inline void pj_flag_lanes(__global int* flags, const int* pts, int lanes, vi m, int bit) {
  int f[PJ_W];
  pj_vstore(m, 0, f);
  for (int l = 0; l < lanes; ++l)
    if (f[l]) flags[pts[l]] |= bit;
}

// Stores the lanes' 3-vectors as (xyz, w[l]) at their points.
inline void pj_store3(__global float4* out, const int* pts, int lanes, v3 v, const float* w) {
  float x[PJ_W], y[PJ_W], z[PJ_W];
  pj_vstore(v.x, 0, x);
  pj_vstore(v.y, 0, y);
  pj_vstore(v.z, 0, z);
  for (int l = 0; l < lanes; ++l) out[pts[l]] = (float4)(x[l], y[l], z[l], w[l]);
}

// ---- §8, curvature filter (§7: robust range in the median ||dGamma||) ----
// Every jet gets the weighted mean of its neighbours' aligned tensors, re-projected on
// its own normal. range_coef multiplies ||Gamma_j' - Gamma_i||_F^2.
__kernel void pj_filter_curvature(__global const float4* pos, __global const int* table, int k,
                                  int row0, int table_row0, int n_rows,
                                  __global const float4* origin, __global const float4* normal,
                                  __global const float8* gamma, WEIGHT_ARGS, float range_coef,
                                  __global float8* gamma_out, __global int* counters,
                                  __global int* flags) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W], idx[PJ_W];
  __global const int* rows[PJ_W];
  const int lanes = pj_lanes(table, k, row0, table_row0, n_rows, pts, rows);
  const v3 pi = pj_gather3(pos, pts), ni = pj_gather3(normal, pts);
  const vf ri = pj_gather_w(pos, pts);
  const vsym gi = pj_gather_sym(gamma, pts);
  vf e[PJ_KMAX];
  vsym g[PJ_KMAX];
  for (int m = 0; m < k; ++m) {
    pj_lane_column(rows, m, idx);
    vf log_q;
    const v3 nj = pj_gather3w(normal, idx, &log_q);
    const vsym gj = vsym_scale(pj_gather_sym(gamma, idx), pj_align_sign_v(nj, ni));
    g[m] = gj;
    vsym dg = gj;
    dg.xx -= gi.xx;
    dg.xy -= gi.xy;
    dg.xz -= gi.xz;
    dg.yy -= gi.yy;
    dg.yz -= gi.yz;
    dg.zz -= gi.zz;
    const v3 d = v3_sub(pi, pj_gather3(origin, idx));
    e[m] = pj_spatial_v(v3_dot(d, d), ri, spatial_scale, spatial_by_ri) +
           range_coef * vsym_norm2(dg) +
           pj_jet_exponent_v(log_q, vsym_norm2(gj), shock_scale, use_quality);
  }
  const vf emin = pj_min_exponent_v(e, k);
  const vi under = pj_empty_sum_v(emin);
  vsym sum = vsym_zero();
  vf wsum = 0.0f;
  for (int m = 0; m < k; ++m) {
    const vf w = select(exp(emin - e[m]), (vf)(1.0f), under);  // under: any finite mean
    sum.xx += w * g[m].xx;
    sum.xy += w * g[m].xy;
    sum.xz += w * g[m].xz;
    sum.yy += w * g[m].yy;
    sum.yz += w * g[m].yz;
    sum.zz += w * g[m].zz;
    wsum += w;
  }
  const vsym out = pj_reproject_v(vsym_scale(sum, 1.0f / wsum), ni);
  float o[6][PJ_W];
  pj_vstore(select(out.xx, gi.xx, under), 0, o[0]);
  pj_vstore(select(out.xy, gi.xy, under), 0, o[1]);
  pj_vstore(select(out.xz, gi.xz, under), 0, o[2]);
  pj_vstore(select(out.yy, gi.yy, under), 0, o[3]);
  pj_vstore(select(out.yz, gi.yz, under), 0, o[4]);
  pj_vstore(select(out.zz, gi.zz, under), 0, o[5]);
  for (int l = 0; l < lanes; ++l)
    gamma_out[pts[l]] = (float8)(o[0][l], o[1][l], o[2][l], o[3][l], o[4][l], o[5][l], 0.0f, 0.0f);
  const int n_under = pj_count_lanes(under, lanes);
  if (n_under) atomic_add(&counters[1], n_under);
  pj_flag_lanes(flags, pts, lanes, under, PJ_FLAG_KEPT_INPUT);
}

// §9 crease indicator: the spatially weighted RMS angle (unoriented) between a point's
// first-round normal n and the normals its neighbours' aligned jets predict at p_i
// (pred, any orientation), each weighted by its spatial term alone.
inline vf pj_spread_of(v3 n, const v3* pred, const vf* spatial, int k) {
  vf sum = 0.0f, wsum = 0.0f;
  for (int m = 0; m < k; ++m) {
    const v3 p = v3_scale(pred[m], select((vf)(1.0f), (vf)(-1.0f), v3_dot(pred[m], n) < 0.0f));
    const vf a = pj_angle_v(n, p);
    const vf w = exp(-spatial[m]);
    sum += w * a * a;
    wsum += w;
  }
  return select((vf)(0.0f), sqrt(sum / wsum), wsum > 0.0f);
}

// ---- §8, normal filter, first round: predictors from the neighbours' jets ----
// The aligned jet j's normal at p_i, n_j - 2 Gamma_j t (t = tangential part of p_i - o_j),
// flipped towards n_i. Range: angle_coef * raw^2 with raw = 1 - |n_i . m| (angle_paper)
// or the angle (robust); position_coef * |p_i - pi_j(i)|^2 (0 = unused).
// With with_spread, also the §9 crease indicator of each point (pj_spread_of above): the
// spatially weighted RMS angle (unoriented) between the point's output normal and the
// same predictors, which this round has at hand.
__kernel void pj_normals_from_jets(__global const float4* pos, __global const int* table, int k,
                                   int row0, int table_row0, int n_rows,
                                   __global const float4* origin, __global const float4* normal,
                                   __global const float8* gamma, WEIGHT_ARGS, float angle_coef,
                                   int angle_paper, float position_coef,
                                   __global float4* normal_out, __global int* marks,
                                   int with_spread, __global float* spread) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W], idx[PJ_W];
  __global const int* rows[PJ_W];
  const int lanes = pj_lanes(table, k, row0, table_row0, n_rows, pts, rows);
  const v3 pi = pj_gather3(pos, pts);
  const vf ri = pj_gather_w(pos, pts);
  const v3 ni = pj_gather3(normal, pts);
  vf e[PJ_KMAX], spatial[PJ_KMAX];
  v3 pred[PJ_KMAX];
  for (int m = 0; m < k; ++m) {
    pj_lane_column(rows, m, idx);
    vf log_q;
    const v3 jn = pj_gather3w(normal, idx, &log_q);
    const vf s = pj_align_sign_v(jn, ni);
    const v3 nj = v3_scale(jn, s);
    const vsym gj = vsym_scale(pj_gather_sym(gamma, idx), s);
    const v3 d = v3_sub(pi, pj_gather3(origin, idx));
    const v3 t = v3_sub(d, v3_scale(nj, v3_dot(d, nj)));
    const v3 gt = vsym_mul(gj, t);
    const vf h = v3_dot(t, gt);
    // |p_i - pi_j(i)|: pi_j(i) = o_j + t + h n_j, so p_i - pi_j(i) = (d.n_j - h) n_j.
    const vf dist = fabs(v3_dot(d, nj) - h);
    v3 mj = v3_normalize(v3_sub(nj, v3_scale(gt, (vf)(2.0f))));
    mj = v3_scale(mj, pj_align_sign_v(mj, ni));
    pred[m] = mj;
    const vf raw = angle_paper ? 1.0f - fabs(v3_dot(ni, mj)) : pj_angle_v(ni, mj);
    spatial[m] = pj_spatial_v(v3_dot(d, d), ri, spatial_scale, spatial_by_ri);
    e[m] = spatial[m] + angle_coef * raw * raw + position_coef * dist * dist +
           pj_jet_exponent_v(log_q, vsym_norm2(gj), shock_scale, use_quality);
  }
  const vf emin = pj_min_exponent_v(e, k);
  const vi summed = ~pj_empty_sum_v(emin);
  v3 sum = v3_splat(0.0f, 0.0f, 0.0f);
  for (int m = 0; m < k; ++m)
    sum = v3_add(sum, v3_scale(pred[m], select((vf)(0.0f), exp(emin - e[m]), summed)));
  const vf len = sqrt(v3_dot(sum, sum));
  const vi under = pj_normal_sum_empty_v(emin, len);
  const v3 out = v3_select(v3_scale(sum, 1.0f / len), ni, under);
  // w carries the point's ln q_i into the later rounds, which then read each neighbour's
  // quality with its normal (one gather fewer per neighbour and round).
  float log_q[PJ_W];
  pj_vstore(pj_gather_w(normal, pts), 0, log_q);
  pj_store3(normal_out, pts, lanes, out, log_q);
  int u[PJ_W];
  pj_vstore(under, 0, u);
  for (int l = 0; l < lanes; ++l) marks[pts[l]] = u[l] != 0;
  if (!with_spread) return;
  float value[PJ_W];
  pj_vstore(pj_spread_of(out, pred, spatial, k), 0, value);
  for (int l = 0; l < lanes; ++l) spread[pts[l]] = value[l];
}

// §9 by spread: a point is active when its spread exceeds the limit (crease_spread x the
// cloud's median).
__kernel void pj_spread_active(int n_points, __global const float* spread, float limit,
                               __global int* active) {
  const int i = get_global_id(0);
  if (i >= n_points) return;
  active[i] = spread[i] > limit;
}

// §9, the further rounds' second family of predictors: the neighbour's current normal
// bent by its jet's curvature to p_i, normalize(n - 2 Gamma_j t), Gamma_j aligned to n and
// t the tangential part of d = p_i - o_j in the jet's frame (jn its normal).
inline v3 pj_bent_normal_v(v3 n, v3 d, v3 jn, vsym gamma) {
  const vf s = pj_align_sign_v(jn, n);
  const v3 nj = v3_scale(jn, s);
  const v3 t = v3_sub(d, v3_scale(nj, v3_dot(d, nj)));
  const v3 gt = vsym_mul(vsym_scale(gamma, s), t);
  return v3_normalize(v3_sub(n, v3_scale(gt, (vf)(2.0f))));
}

// A later round's exponent of predictor m (turned to n_i's side) at p_i: the spatial term,
// the angle to n_i, the distance of p_i from the plane (p_j, m), and the jet's term.
inline vf pj_round_exponent_v(vf spatial, vf jet, v3 ni, v3 m, v3 pi, v3 pj, float angle_coef,
                              int angle_paper, float position_coef) {
  const vf dist = fabs(v3_dot(m, v3_sub(pi, pj)));
  const vf raw = angle_paper ? 1.0f - fabs(v3_dot(ni, m)) : pj_angle_v(ni, m);
  return spatial + angle_coef * raw * raw + position_coef * dist * dist + jet;
}

// The weighted sum of k predictors with exponents e (shifted by their smallest, emin),
// and the sum of the weights.
inline v3 pj_weighted_normals_v(const v3* pred, const vf* e, int k, vf* emin, vf* wsum) {
  *emin = pj_min_exponent_v(e, k);
  const vi summed = ~pj_empty_sum_v(*emin);
  v3 sum = v3_splat(0.0f, 0.0f, 0.0f);
  vf ws = 0.0f;
  for (int m = 0; m < k; ++m) {
    const vf w = select((vf)(0.0f), exp(*emin - e[m]), summed);
    sum = v3_add(sum, v3_scale(pred[m], w));
    ws += w;
  }
  *wsum = ws;
  return sum;
}

// §9, the share of the bent family from the two families' disagreements a = 1 - |sum w m|
// / sum w: 1/2 where they agree as well, 1 (0) where the bent (flat) one's is smaller by
// family_ramp of their sum or more, linear between; 0 where both are perfect.
inline vf pj_bent_share_v(vf a_flat, vf a_bent, float family_ramp) {
  const vf total = a_flat + a_bent;
  const vf x = (a_flat - a_bent) / (2.0f * family_ramp * total);
  return select((vf)(0.0f), clamp(0.5f + x, 0.0f, 1.0f), total > 0.0f);
}

// §9, a later round: predictors are the neighbours' current normals, position = distance
// of p_i from the plane (p_j, m_j). The further rounds (model != 0) also form the bent
// predictors (pj_bent_normal_v), and the output is the blend (1 - s) mean_flat + s
// mean_bent of the two families' weighted means: model 1, the first further round,
// computes each point's share s of the bent family (pj_bent_share_v) and records it in
// `bent`; model 2 uses the recorded share. With use_list the
// work-items cover the points list[row0 ..] (§9: the active ones; the others keep their
// normal in both buffers), else the rows row0 ..; n_rows counts either. marks
// accumulate the underflows of all rounds. current[j].w is ln q_j (written by the first
// round, passed on by each), so a neighbour's quality comes with its normal.
__kernel void pj_normals_from_normals(__global const float4* pos, __global const int* table, int k,
                                      int row0, int table_row0, int n_rows,
                                      __global const float4* origin, __global const float4* normal,
                                      __global const float8* gamma, WEIGHT_ARGS, float angle_coef,
                                      int angle_paper, float position_coef,
                                      __global const float4* current, __global const int* list,
                                      int use_list, int model, float family_ramp,
                                      __global float* bent, __global float4* normal_out,
                                      __global int* marks) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W], idx[PJ_W];
  __global const int* rows[PJ_W];
  const int lanes = pj_lanes(table, k, row0, table_row0, n_rows, pts, rows);
  if (use_list) {
    for (int l = 0; l < PJ_W; ++l) {
      pts[l] = list[pts[l]];
      rows[l] = table + (size_t)(pts[l] - table_row0) * k;
    }
  }
  vf log_qi;
  const v3 pi = pj_gather3(pos, pts), ni = pj_gather3w(current, pts, &log_qi);
  const vf ri = pj_gather_w(pos, pts);
  vf e[PJ_KMAX], eb[PJ_KMAX];
  v3 pred[PJ_KMAX], predb[PJ_KMAX];
  for (int m = 0; m < k; ++m) {
    pj_lane_column(rows, m, idx);
    vf log_qj;  // ln q_j, carried in w by the rounds (pj_normals_from_jets)
    const v3 nj = pj_gather3w(current, idx, &log_qj);
    // The position term is off by default: its gather is then skipped (dist 0, exact).
    const v3 pj = position_coef > 0.0f ? pj_gather3(pos, idx) : pi;
    const v3 d = v3_sub(pi, pj_gather3(origin, idx));
    const vf spatial = pj_spatial_v(v3_dot(d, d), ri, spatial_scale, spatial_by_ri);
    const vf g2 = shock_scale > 0.0f ? vsym_norm2(pj_gather_sym(gamma, idx)) : (vf)(0.0f);
    const vf jet = pj_jet_exponent_v(log_qj, g2, shock_scale, use_quality);
    const v3 mj = v3_scale(nj, pj_align_sign_v(nj, ni));
    pred[m] = mj;
    e[m] =
        pj_round_exponent_v(spatial, jet, ni, mj, pi, pj, angle_coef, angle_paper, position_coef);
    if (model) {
      v3 b = pj_bent_normal_v(nj, d, pj_gather3(normal, idx), pj_gather_sym(gamma, idx));
      b = v3_scale(b, pj_align_sign_v(b, ni));
      predb[m] = b;
      eb[m] =
          pj_round_exponent_v(spatial, jet, ni, b, pi, pj, angle_coef, angle_paper, position_coef);
    }
  }
  vf emin, wsum;
  v3 sum = pj_weighted_normals_v(pred, e, k, &emin, &wsum);
  if (model) {
    vf eminb, wsumb;
    const v3 sumb = pj_weighted_normals_v(predb, eb, k, &eminb, &wsumb);
    const vi empty = pj_empty_sum_v(emin), emptyb = pj_empty_sum_v(eminb);
    const vf wf = select(wsum, (vf)(1.0f), empty), wb = select(wsumb, (vf)(1.0f), emptyb);
    vf share;
    if (model == 1) {
      share = pj_bent_share_v(1.0f - sqrt(v3_dot(sum, sum)) / wf,
                              1.0f - sqrt(v3_dot(sumb, sumb)) / wb, family_ramp);
      float s[PJ_W];
      pj_vstore(share, 0, s);
      for (int l = 0; l < lanes; ++l) bent[pts[l]] = s[l];
    } else {
      float s[PJ_W];
      for (int l = 0; l < PJ_W; ++l) s[l] = l < lanes ? bent[pts[l]] : 0.0f;
      share = pj_vload(0, s);
    }
    // An empty family has no say; the blend is empty only where both are.
    share = select(select(share, (vf)(0.0f), emptyb), (vf)(1.0f), empty & ~emptyb);
    sum = v3_add(v3_scale(sum, (1.0f - share) / wf), v3_scale(sumb, share / wb));
    emin = select(emin, eminb, empty);
  }
  const vf len = sqrt(v3_dot(sum, sum));
  const vi under = pj_normal_sum_empty_v(emin, len);
  const v3 out = v3_select(v3_scale(sum, 1.0f / len), ni, under);
  float ox[PJ_W], oy[PJ_W], oz[PJ_W];
  int ou[PJ_W];
  pj_vstore(out.x, 0, ox);
  pj_vstore(out.y, 0, oy);
  pj_vstore(out.z, 0, oz);
  pj_vstore(under, 0, ou);
  float oq[PJ_W];
  pj_vstore(log_qi, 0, oq);
  for (int l = 0; l < lanes; ++l) {
    normal_out[pts[l]] = (float4)(ox[l], oy[l], oz[l], oq[l]);
    marks[pts[l]] |= ou[l] != 0;
  }
}

// Counts the non-zero marks (underflowed points of the normal stage).
__kernel void pj_count_marks(__global const int* marks, int n, __global int* counters,
                             __global int* flags) {
  const int i = get_global_id(0);
  if (i >= n) return;
  if (!marks[i]) return;
  atomic_inc(&counters[1]);
  flags[i] |= PJ_FLAG_KEPT_INPUT;
}

// ---- §10, the jet update ----
// e_z := the filtered normal (its jet aligned to it first, so the rotation is the small
// one: an aligned jet negates Gamma and its offset), Gamma re-projected onto it.
// In place: each work-item reads its own jet whole before writing it back.
__kernel void pj_update_jets(int n_points, __global float4* origin, __global float4* normal,
                             __global float8* gamma, __global const float4* filtered) {
  if ((int)get_global_id(0) * PJ_W >= n_points) return;
  int pts[PJ_W];
  const int lanes = pj_point_lanes(n_points, pts);
  const v3 nj = pj_gather3(normal, pts), n = v3_normalize(pj_gather3(filtered, pts));
  const vf log_q = pj_gather_w(normal, pts), offset = pj_gather_w(origin, pts);
  const vf s = pj_align_sign_v(nj, n);
  const vsym g = pj_reproject_v(vsym_scale(pj_gather_sym(gamma, pts), s), n);
  float q[PJ_W], c[PJ_W], o[6][PJ_W];
  pj_vstore(log_q, 0, q);
  pj_vstore(s * offset, 0, c);
  pj_vstore(g.xx, 0, o[0]);
  pj_vstore(g.xy, 0, o[1]);
  pj_vstore(g.xz, 0, o[2]);
  pj_vstore(g.yy, 0, o[3]);
  pj_vstore(g.yz, 0, o[4]);
  pj_vstore(g.zz, 0, o[5]);
  pj_store3(normal, pts, lanes, n, q);  // every lane has read its own jet above
  for (int l = 0; l < lanes; ++l) {
    const int i = pts[l];
    origin[i].w = c[l];
    gamma[i] = (float8)(o[0][l], o[1][l], o[2][l], o[3][l], o[4][l], o[5][l], 0.0f, 0.0f);
  }
}

// Robust point filters: the angle between n_i and jet j's normal (flipped towards n_i),
// so that a jet of the other side of a crease does not pull the point. 0 = off.
inline vf pj_point_angle_v(v3 ni, v3 nj, float angle_coef) {
  if (!(angle_coef > 0.0f)) return 0.0f;
  const vf a = pj_angle_v(ni, v3_scale(nj, pj_align_sign_v(nj, ni)));
  return angle_coef * a * a;
}

// ---- §8, drifting point filter: the mean of the vertical projections pi_j(i) ----
// position_coef * |p_i - pi_j(i)|^2.
__kernel void pj_points_drifting(__global const float4* pos, __global const int* table, int k,
                                 int row0, int table_row0, int n_rows,
                                 __global const float4* origin, __global const float4* normal,
                                 __global const float8* gamma, WEIGHT_ARGS, float position_coef,
                                 float angle_coef, __global float4* pos_out, __global int* counters,
                                 __global int* flags) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W], idx[PJ_W];
  __global const int* rows[PJ_W];
  const int lanes = pj_lanes(table, k, row0, table_row0, n_rows, pts, rows);
  const v3 pi = pj_gather3(pos, pts), ni = pj_gather3(normal, pts);
  const vf ri = pj_gather_w(pos, pts);
  vf e[PJ_KMAX];
  v3 off[PJ_KMAX];
  for (int m = 0; m < k; ++m) {
    pj_lane_column(rows, m, idx);
    vf log_q;
    const v3 nj = pj_gather3w(normal, idx, &log_q);
    const vsym gj = pj_gather_sym(gamma, idx);
    const v3 d = v3_sub(pi, pj_gather3(origin, idx));
    const v3 t = v3_sub(d, v3_scale(nj, v3_dot(d, nj)));
    // pi_j(i) = o_j + t + h n_j: the sign of n_j cancels (an aligned jet negates h too).
    // Kept as the offset pi_j(i) - p_i = t + h n_j - d: nearby points keep their digits.
    off[m] = v3_sub(v3_add(t, v3_scale(nj, v3_dot(t, vsym_mul(gj, t)))), d);
    e[m] = pj_spatial_v(v3_dot(d, d), ri, spatial_scale, spatial_by_ri) +
           position_coef * v3_dot(off[m], off[m]) + pj_point_angle_v(ni, nj, angle_coef) +
           pj_jet_exponent_v(log_q, vsym_norm2(gj), shock_scale, use_quality);
  }
  const vf emin = pj_min_exponent_v(e, k);
  const vi under = pj_empty_sum_v(emin);
  v3 sum = v3_splat(0.0f, 0.0f, 0.0f);
  vf wsum = 0.0f;
  for (int m = 0; m < k; ++m) {
    const vf w = select(exp(emin - e[m]), (vf)(1.0f), under);
    sum = v3_add(sum, v3_scale(off[m], w));
    wsum += w;
  }
  const v3 moved = v3_add(pi, v3_scale(sum, select(1.0f / wsum, (vf)(0.0f), under)));
  float w[PJ_W];
  pj_vstore(ri, 0, w);
  pj_store3(pos_out, pts, lanes, moved, w);
  const int n_under = pj_count_lanes(under, lanes);
  if (n_under) atomic_add(&counters[1], n_under);
  pj_flag_lanes(flags, pts, lanes, under, PJ_FLAG_KEPT_INPUT);
}

// ---- §8, non-drifting point filter: along n_i only ----
// The ray p_i + t n_i meets jet j's quadric (x - o_j) . n_j = (x - o_j)^T Gamma_j (x - o_j)
// at A t^2 + B t + C = 0 with D = p_i - o_j: A = n_i^T Gamma n_i,
// B = 2 D^T Gamma n_i - n_j . n_i, C = D^T Gamma D - n_j . D; smallest |t|, stable form.
// A missed ray has no weight. position_coef * t^2.
__kernel void pj_points_non_drifting(__global const float4* pos, __global const int* table, int k,
                                     int row0, int table_row0, int n_rows,
                                     __global const float4* origin, __global const float4* normal,
                                     __global const float8* gamma, WEIGHT_ARGS, float position_coef,
                                     float angle_coef, __global float4* pos_out,
                                     __global int* counters, __global int* flags) {
  if ((int)get_global_id(0) * PJ_W >= n_rows) return;
  int pts[PJ_W], idx[PJ_W];
  __global const int* rows[PJ_W];
  const int lanes = pj_lanes(table, k, row0, table_row0, n_rows, pts, rows);
  const v3 pi = pj_gather3(pos, pts), ni = pj_gather3(normal, pts);
  const vf ri = pj_gather_w(pos, pts);
  vf e[PJ_KMAX], tj[PJ_KMAX];
  vi any_miss = 0;
  for (int m = 0; m < k; ++m) {
    pj_lane_column(rows, m, idx);
    vf log_q;
    const v3 nj = pj_gather3w(normal, idx, &log_q);
    const vsym gj = pj_gather_sym(gamma, idx);
    const v3 d = v3_sub(pi, pj_gather3(origin, idx));
    const v3 gn = vsym_mul(gj, ni);
    const vf A = v3_dot(ni, gn);
    const vf B = 2.0f * v3_dot(d, gn) - v3_dot(nj, ni);
    const vf C = v3_dot(d, vsym_mul(gj, d)) - v3_dot(nj, d);
    vf t;
    const vi hit = pj_smallest_root_v(A, B, C, &t);
    any_miss |= ~hit;
    tj[m] = select((vf)(0.0f), t, hit);
    e[m] = select((vf)(INFINITY),
                  pj_spatial_v(v3_dot(d, d), ri, spatial_scale, spatial_by_ri) +
                      position_coef * t * t + pj_point_angle_v(ni, nj, angle_coef) +
                      pj_jet_exponent_v(log_q, vsym_norm2(gj), shock_scale, use_quality),
                  hit);
  }
  const int n_missed = pj_count_lanes(any_miss, lanes);
  if (n_missed) atomic_add(&counters[2], n_missed);
  pj_flag_lanes(flags, pts, lanes, any_miss, PJ_FLAG_MISSED_RAY);
  const vf emin = pj_min_exponent_v(e, k);
  const vi under = pj_empty_sum_v(emin);
  vf sum = 0.0f, wsum = 0.0f;
  for (int m = 0; m < k; ++m) {
    const vf w = select(exp(emin - e[m]), (vf)(1.0f), under);
    sum += w * tj[m];
    wsum += w;
  }
  const vf step = select(sum / wsum, (vf)(0.0f), under);
  float w[PJ_W];
  pj_vstore(ri, 0, w);
  pj_store3(pos_out, pts, lanes, v3_add(pi, v3_scale(ni, step)), w);
  const int n_under = pj_count_lanes(under, lanes);
  if (n_under) atomic_add(&counters[1], n_under);
  pj_flag_lanes(flags, pts, lanes, under, PJ_FLAG_KEPT_INPUT);
}

// §7: the ||Gamma_j' - Gamma_i||_F of the sampled rows (every stride-th row, all m >= 1),
// for the median the robust curvature range is measured in.
__kernel void pj_gamma_differences(__global const int* table, int k, int row0, int table_row0,
                                   int n_rows, int stride, __global const float4* normal,
                                   __global const float8* gamma, __global float* out) {
  const int li = get_global_id(0);
  if (li >= n_rows) return;
  const int i = row0 + li;
  if (i % stride) return;
  const int s = i / stride;  // sample index
  __global const int* row = table + (size_t)(i - table_row0) * k;
  const float3 ni = normal[i].xyz;
  const float8 gi = gamma[i];
  for (int m = 1; m < k; ++m) {
    const int j = row[m];
    const float8 gj = pj_align_sign(normal[j].xyz, ni) * gamma[j];
    out[(size_t)s * (k - 1) + (m - 1)] = sqrt(pj_sym_norm2(gj - gi));
  }
}
