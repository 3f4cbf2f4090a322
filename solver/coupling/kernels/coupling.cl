/* Build defines: DIM, N_DRAWN, PERIODIC_Y, PERIOD_Y, SF_CLAMP, S_DT, S_T, S_TC, S_TPREV.
 * Uses: common.cl, cells.cl. */
/* Fluid-structure coupling through the dynamic boundary condition: structure particles live
 * twice, in the structure's own arrays (Total Lagrangian) and in the sorted fluid arrays (as
 * moving boundaries). Each evaluation copies the structure's positions and velocities into the
 * fluid arrays and brings the fluid force back. slot[] maps a particle id to its sorted place. */

/* A structure keeps its own, unwrapped positions (a body periodic along y spans one period
 * and its pairs across the ends carry the period); the fluid's arrays hold them in the
 * periodic frame, [DMIN, DMIN + period), as every fluid position is. */
#if PERIODIC_Y && DIM == 3
#define FLUID_FRAME(p) periodic_wrap(p)
inline vec PERIOD_NEAREST(vec d) {
  d.y -= PERIOD_Y * round(d.y / PERIOD_Y);
  return d;
}
#else
#define FLUID_FRAME(p) (p)
#define PERIOD_NEAREST(d) (d)
#endif

__kernel void id_slots(const uint n, __global const uint *id, __global uint *slot) {
  const uint i = get_global_id(0);
  /* ids from N_DRAWN on (particles an inlet made) are fluid, which no structure looks up */
  if (i < n && id[i] < N_DRAWN) slot[id[i]] = i;
}

__kernel void sync_body(const uint ns, __global const uint *sid, __global const uint *sflag,
                         __global const uint *slot, __global const vec *xs,
                         __global const vec *vs, __global vec *pos, __global vec *vel) {
  const uint s = get_global_id(0);
  if (s >= ns || (sflag[s] & SF_CLAMP)) return;
  const uint i = slot[sid[s]];
  pos[i] = FLUID_FRAME(xs[s]);
  vel[i] = vs[s];
}

/* After the trial of a symplectic fluid step's structure sub-steps, the fluid's corrector sees
 * the structure at the mean of its step-start position (still in pos since sync_body) and its
 * trial step-end one, moving at the trial's mean velocity over the step, dx / dt: the structure
 * particles' density then integrates the displacement the structure made. */
__kernel void sync_body_mean(const uint ns, __global const uint *sid, __global const uint *sflag,
                              __global const uint *slot, __global const vec *xs,
                              __global vec *pos, __global vec *vel, __global const real *state) {
  const uint s = get_global_id(0);
  if (s >= ns || (sflag[s] & SF_CLAMP)) return;
  const uint i = slot[sid[s]];
  /* the displacement over the step, x0 taken to the structure's (unwrapped) frame */
  const vec d = PERIOD_NEAREST(xs[s] - pos[i]);
  pos[i] = FLUID_FRAME(xs[s] - (real)0.5 * d);
  vel[i] = d / state[S_DT];
}

__kernel void gather_solid_force(const uint ns, __global const uint *sid,
                                 __global const uint *sflag, __global const uint *slot,
                                 __global const vec *ace, __global vec *afluid) {
  const uint s = get_global_id(0);
  if (s >= ns) return;
  afluid[s] = (sflag[s] & SF_CLAMP) ? (vec)(0) : ace[slot[sid[s]]];
}

/* The structure's clock for sub-step j of k inside the fluid step just sized by
 * dt_finish_coupled: its own dt and the sub-step's start and end times (for moving clamps). */
__kernel void sub_clock(__global const real *fstate, __global real *sstate, const uint k,
                        const uint j) {
  if (get_global_id(0) != 0) return;
  const real dt = fstate[S_DT] / (real)k;
  const real t0 = fstate[S_TPREV];
  sstate[S_DT] = dt;
  sstate[S_TPREV] = t0 + (real)j * dt;
  sstate[S_T] = t0 + (real)(j + 1) * dt;
  sstate[S_TC] = 0;
}

/* Verlet fluid steps: the structure's step takes the fluid force F^n, known at its start, as
 * if it held over the step. Once F^(n+1) is known, the velocity gets the other half of the
 * trapezoid, v += dt^n / 2 (F^(n+1) - F^n). Positions keep F^n, as velocity Verlet does.
 * Holding F^n alone integrates the fluid's pushback explicitly. On a flap standing in a still
 * tank that grew the flap's particle-scale modes 0.026 -> 0.31 m/s (median speed) in 0.05 s;
 * with this correction, 0.015 -> 0.023, as the co-integrated symplectic step gives
 * (tests/coupling/test_coupling_stability.py). state[S_DT] still holds dt^n here, since the kernel
 * runs before the step's dt reduction. */
__kernel void complete_fluid_kick(const uint ns, __global const uint *sflag,
                                  __global const real *state, __global vec *v,
                                  __global const vec *afluid, __global vec *afluid_prev,
                                  const uint first) {
  const uint s = get_global_id(0);
  if (s >= ns) return;
  const vec a = afluid[s];
  if (!first && !(sflag[s] & SF_CLAMP)) v[s] += ((real)0.5 * state[S_DT]) * (a - afluid_prev[s]);
  afluid_prev[s] = a;
}
