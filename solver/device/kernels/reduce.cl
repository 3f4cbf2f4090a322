/* Build defines: CFL, COUPLED, C_DTMIN, C_NACTIVE, C_STEP, DT_HUGE, DT_MAX, DT_MIN, S_DT,
 * S_DTCV, S_DTF, S_T, S_TC, S_TPREV.
 * Uses: common.cl. */
/* dt = CFL * min over particles of their own limit, reduced on the device in two stages;
 * the second stage also advances the simulated time (Kahan-compensated, so that single
 * precision keeps the clock over hundreds of thousands of steps). */

/* Clamp dt to [DT_MIN, DT_MAX] (counting floors), store it and advance the clock. */
inline void commit_dt(real dt, __global real *state, __global uint *counters) {
  if (dt > DT_MAX) dt = DT_MAX;
  if (!(dt >= DT_MIN)) {
    dt = DT_MIN;
    counters[C_DTMIN]++;
  }
  state[S_DT] = dt;
  const real t = state[S_T];
  state[S_TPREV] = t;
  const real y = dt - state[S_TC];
  const real tn = t + y;
  state[S_TC] = (tn - t) - y;
  state[S_T] = tn;
  counters[C_STEP]++;
}

/* The minimum of m over the work-group (power-of-two local size), in every work-item; the
 * caller passes a barrier before it uses tmp again. */
inline real workgroup_min(real m, __local real *tmp) {
  const uint lid = get_local_id(0), nl = get_local_size(0);
  tmp[lid] = m;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint s = nl / 2; s > 0; s >>= 1) {
    if (lid < s) tmp[lid] = RMIN(tmp[lid], tmp[lid + s]);
    barrier(CLK_LOCAL_MEM_FENCE);
  }
  return tmp[0];
}

__kernel void dt_partial(__global const uint *counters, __global const real *dtlim,
                         __global real *partial, const uint offset, __local real *tmp) {
  const uint n = counters[C_NACTIVE];
  real m = DT_HUGE;
  for (uint i = get_global_id(0); i < n; i += get_global_size(0)) m = RMIN(m, dtlim[i]);
  m = workgroup_min(m, tmp);
  if (get_local_id(0) == 0) partial[offset + get_group_id(0)] = m;
}

__kernel void dt_finish(const uint ngroups, __global const real *partial,
                        __global real *state, __global uint *counters, __local real *tmp) {
  real m = DT_HUGE;
  for (uint k = get_local_id(0); k < ngroups; k += get_local_size(0)) m = RMIN(m, partial[k]);
  m = workgroup_min(m, tmp);
  if (get_local_id(0) == 0) commit_dt(CFL * m, state, counters);
}

#if COUPLED
/* Coupled scenes: the fluid's partial minima in partial[0, ngf), the structure's after them.
 * The structure may take k sub-steps per fluid step, so the fluid step is capped at k times
 * the structure's own limit (k = 1: one rate for both). Both limits are kept for the host,
 * which chooses k from them. */
__kernel void dt_finish_coupled(const uint ngf, const uint ngs, const uint ksub,
                                __global const real *partial, __global real *state,
                                __global uint *counters, __local real *tmp) {
  const uint lid = get_local_id(0), nl = get_local_size(0);
  real mf = DT_HUGE, ms = DT_HUGE;
  for (uint k = lid; k < ngf; k += nl) mf = RMIN(mf, partial[k]);
  for (uint k = lid; k < ngs; k += nl) ms = RMIN(ms, partial[ngf + k]);
  mf = workgroup_min(mf, tmp);
  barrier(CLK_LOCAL_MEM_FENCE);
  ms = workgroup_min(ms, tmp);
  if (lid == 0) {
    const real dtf = CFL * mf, dts = CFL * ms;
    state[S_DTF] = dtf;
    state[S_DTCV] = dts;
    commit_dt(RMIN(dtf, (real)ksub * dts), state, counters);
  }
}
#endif
