/* Build defines: CODE_SHIFT, C_NACTIVE, DIM, HAS_CLAMP_MOTION, HAS_FLUID_MOTION, MO_C,
 * MO_END, MO_K, MO_KIND, MO_LINEAR, MO_P, MO_ROT, MO_ROTSIN, MO_SER_LEN, MO_SER_OFF,
 * MO_SER_STRIDE, MO_START, MO_STRIDE, MO_TSERIES, MS_COS, MS_D, MS_DD, MS_SIN, MS_STARTED,
 * MS_STRIDE, MS_THD, S_DT, S_T, S_TC, S_TPREV, TYPE_MASK, T_MOVING.
 * Uses: common.cl, cells.cl. */
/* Prescribed motion of boundary particles (DualSPHysics' mvrect, mvrot, mvrotsinu, mvfile,
 * mvrotfile), evaluated on the device from the simulated time: a motion is a displacement
 * d(t) plus a rotation by theta(t) about an axis through c, applied to the reference
 * position X0; velocities are the exact time derivatives. The table's columns per motion (MO_*,
 * MO_STRIDE reals a row: kind, start, end, c(3), k(3), p(3), series offset, length and
 * stride) and the kind codes (MO_LINEAR ...) are build defines from solver/device/layout.py. */

/* Linear interpolation in a series (t_k, v_k[0..nv)), with its slope; held outside. */
inline real series_at(__global const real *ser, uint off, uint len, uint stride, uint comp,
                      real t, real *slope) {
  __global const real *s = ser + off;
  *slope = 0;
  if (t <= s[0]) return s[1 + comp];
  if (t >= s[(len - 1) * stride]) return s[(len - 1) * stride + 1 + comp];
  uint lo = 0, hi = len - 1;
  while (hi - lo > 1) {
    const uint mid = (lo + hi) / 2;
    if (s[mid * stride] <= t) lo = mid; else hi = mid;
  }
  const real t0 = s[lo * stride], t1 = s[hi * stride];
  const real v0 = s[lo * stride + 1 + comp], v1 = s[hi * stride + 1 + comp];
  *slope = (v1 - v0) / (t1 - t0);
  return v0 + *slope * (t - t0);
}

/* A motion at one time, as the rigid transform every particle it moves shares: the rotation
 * (cos, sin of theta and its rate) and the displacement with its rate. Packed per motion in
 * MS_STRIDE reals (MS_* columns, from solver/device/layout.py): cos, sin, thd, d(3), dd(3),
 * started (1 or 0). */

/* Motion m at time t as its transform; active: whether t is past its start (before it, the
 * particles rest at X0 and the transform is not used). */
inline void motion_eval(__global const real *tab, __global const real *ser, uint m, real t,
                        real *cs, real *sn, real *thd_out, real4 *d_out, real4 *dd_out,
                        bool *active) {
  __global const real *mo = tab + m * MO_STRIDE;
  const int kind = (int)mo[MO_KIND];
  const real start = mo[MO_START], end = mo[MO_END];
  *active = t > start;
  *cs = 1;
  *sn = 0;
  *thd_out = 0;
  *d_out = (real4)(0);
  *dd_out = (real4)(0);
  if (!*active) return;
  const bool moving = t < end;
  const real te = moving ? t : end;
  const real4 p = (real4)(mo[MO_P], mo[MO_P + 1], mo[MO_P + 2], 0);
  real4 d = (real4)(0), dd = (real4)(0);
  real th = 0, thd = 0;
  if (kind == MO_LINEAR) {
    d = p * (te - start);
    dd = p;
  } else if (kind == MO_ROT) {
    th = p.x * (te - start);
    thd = p.x;
  } else if (kind == MO_ROTSIN) {
    const real w = (real)6.283185307179586 * p.y;
    th = p.x * sin(w * (te - start) + p.z) - p.x * sin(p.z);
    thd = p.x * w * cos(w * (te - start) + p.z);
  } else {
    const uint off = (uint)mo[MO_SER_OFF], len = (uint)mo[MO_SER_LEN];
    const uint st = (uint)mo[MO_SER_STRIDE];
    if (kind == MO_TSERIES) {
      real sx, sy, sz;
      d = (real4)(series_at(ser, off, len, st, 0, te, &sx), series_at(ser, off, len, st, 1, te, &sy),
                  series_at(ser, off, len, st, 2, te, &sz), 0);
      dd = (real4)(sx, sy, sz, 0);
    } else {
      th = series_at(ser, off, len, st, 0, te, &thd);
    }
  }
  if (!moving) {
    dd = (real4)(0);
    thd = 0;
  }
  *cs = cos(th);
  *sn = sin(th);
  *thd_out = thd;
  *d_out = d;
  *dd_out = dd;
}

/* Position and velocity of reference point x0 (3D coordinates) under motion m's transform
 * (cos, sin, thd, d, dd) about its axis (c, k). */
inline void motion_transform(__global const real *tab, uint m, real cs, real sn, real thd,
                             real4 d, real4 dd, real4 x0, real4 *x, real4 *v) {
  __global const real *mo = tab + m * MO_STRIDE;
  const real4 c = (real4)(mo[MO_C], mo[MO_C + 1], mo[MO_C + 2], 0);
  const real4 k = (real4)(mo[MO_K], mo[MO_K + 1], mo[MO_K + 2], 0);
  /* Rodrigues: R r = r cos + (k x r) sin + k (k.r)(1 - cos) */
  const real4 r = x0 - c;
  const real4 kr = cross(k, r);
  const real4 rr = r * cs + kr * sn + k * (dot(k, r) * ((real)1 - cs));
  *x = c + rr + d;
  *v = thd * cross(k, rr) + dd;
}

/* Position and velocity of reference point x0 (3D coordinates) under motion m at time t. */
inline void motion_apply(__global const real *tab, __global const real *ser, uint m, real t,
                         real4 x0, real4 *x, real4 *v) {
  real cs, sn, thd;
  real4 d, dd;
  bool active;
  motion_eval(tab, ser, m, t, &cs, &sn, &thd, &d, &dd, &active);
  if (!active) {
    *x = x0;
    *v = (real4)(0);
    return;
  }
  motion_transform(tab, m, cs, sn, thd, d, dd, x0, x, v);
}

inline real4 to3(vec a) {
#if DIM == 2
  return (real4)(a.x, 0, a.y, 0);
#else
  return (real4)(a.x, a.y, a.z, 0);
#endif
}

inline vec from3(real4 a) {
#if DIM == 2
  return (vec)(a.x, a.z);
#else
  return (vec)(a.x, a.y, a.z, 0);
#endif
}

/* which: 0 the step's start time, 1 its middle, 2 its end (after dt_finish). */
inline real motion_time(__global const real *state, uint which) {
  if (which == 1) return state[S_TPREV] + (real)0.5 * state[S_DT];
  return state[S_T] - state[S_TC];
}

#if HAS_FLUID_MOTION
/* One work-item per motion: its transform at the step's middle (1) or end (2), once, so that
 * the particles share one series lookup and one cos and sin instead of each taking its own.
 * MS_STARTED marks a motion that has started; before that its particles rest at X0. */
__kernel void fluid_motion_eval(const uint nmotions, __global const real *state,
                                const uint which, __global const real *mtab,
                                __global const real *mser, __global real *mstate) {
  const uint m = get_global_id(0);
  if (m >= nmotions) return;
  real cs, sn, thd;
  real4 d, dd;
  bool active;
  motion_eval(mtab, mser, m, motion_time(state, which), &cs, &sn, &thd, &d, &dd, &active);
  __global real *o = mstate + m * MS_STRIDE;
  o[MS_COS] = cs;
  o[MS_SIN] = sn;
  o[MS_THD] = thd;
  o[MS_D] = d.x;
  o[MS_D + 1] = d.y;
  o[MS_D + 2] = d.z;
  o[MS_DD] = dd.x;
  o[MS_DD + 1] = dd.y;
  o[MS_DD + 2] = dd.z;
  o[MS_STARTED] = active ? (real)1 : (real)0;
}

__kernel void fluid_motion(__global const uint *counters, __global const uint *code,
                           __global const uint *id, __global const vec *x0_by_id,
                           __global const real *mtab, __global const real *mstate,
                           __global vec *pos, __global vec *vel) {
  const uint i = get_global_id(0);
  if (i >= counters[C_NACTIVE]) return;
  const uint c = code[i];
  if ((c & TYPE_MASK) != T_MOVING) return;
  const uint m = c >> CODE_SHIFT;
  __global const real *o = mstate + m * MS_STRIDE;
  const vec x0 = x0_by_id[id[i]];
  if (o[MS_STARTED] == (real)0) {
    pos[i] = x0;
    vel[i] = (vec)(0);
    return;
  }
  real4 x, v;
  motion_transform(mtab, m, o[MS_COS], o[MS_SIN], o[MS_THD],
                   (real4)(o[MS_D], o[MS_D + 1], o[MS_D + 2], 0),
                   (real4)(o[MS_DD], o[MS_DD + 1], o[MS_DD + 2], 0), to3(x0), &x, &v);
  pos[i] = periodic_wrap(from3(x));
  vel[i] = from3(v);
}
#endif

#if HAS_CLAMP_MOTION
#define CLAMP_MOTION_PARAMS                                                                    \
  __global const int *smotion, __global const vec *x0, __global const real *mtab,              \
      __global const real *mser, __global vec *x, __global vec *v
inline void clamp_motion_at(const uint s, const real t, CLAMP_MOTION_PARAMS) {
  const int m = smotion[s];
  if (m < 0) return;
  real4 xn, vn;
  motion_apply(mtab, mser, (uint)m, t, to3(x0[s]), &xn, &vn);
  x[s] = from3(xn);
  v[s] = from3(vn);
}

__kernel void clamp_motion(const uint ns, __global const real *state, const uint which,
                           CLAMP_MOTION_PARAMS) {
  const uint s = get_global_id(0);
  if (s >= ns) return;
  clamp_motion_at(s, motion_time(state, which), smotion, x0, mtab, mser, x, v);
}
#endif
