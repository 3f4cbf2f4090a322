/* Build defines: C_NACTIVE, C_NAN, C_OUTPOS, C_OUTRHO, C_STEP, DIM, H,
 * INTEGRATOR_SYMPLECTIC, INTEGRATOR_VERLET, NAN_STATE, NCELLS, OUT_NAN, OUT_POS, OUT_RHO,
 * RHO0, RHO_OUT_MAX, RHO_OUT_MIN, SHIFTING, SHIFT_A, S_DT, TYPE_MASK, T_FLUID,
 * VERLET_STEPS.
 * Uses: common.cl, eos.cl, cells.cl. */
/* Time integration of fluid and dynamic-boundary particles, with dt read from the device
 * state (never from the host). Fluid particles whose density leaves the band or whose state
 * is not finite are flagged out; they are excluded at the next sort. */

inline void check_fluid(uint i, vec p, vec v, real r, __global uint *code,
                        __global uint *counters) {
#if DIM == 2
  if (!(RFINITE(r) && RFINITE(p.x) && RFINITE(p.y) && RFINITE(v.x) && RFINITE(v.y))) {
#else
  if (!(RFINITE(r) && RFINITE(p.x) && RFINITE(p.y) && RFINITE(p.z) && RFINITE(v.x) &&
        RFINITE(v.y) && RFINITE(v.z))) {
#endif
    code[i] |= OUT_NAN;
    atomic_or(&counters[C_NAN], NAN_STATE);
  } else if (cell_of(p) == NCELLS) {
    /* flagged here so that an output after this step already leaves it out */
    code[i] |= OUT_POS;
    atomic_inc(&counters[C_OUTPOS]);
  } else if (r < RHO_OUT_MIN || r > RHO_OUT_MAX) {
    code[i] |= OUT_RHO;
    atomic_inc(&counters[C_OUTRHO]);
  }
}

#if INTEGRATOR_SYMPLECTIC
__kernel void symplectic_predictor(__global const uint *counters, __global const real *state,
                                   __global vec *pos, __global vec *vel, __global real *rho,
                                   __global const uint *code, __global const vec *ace,
                                   __global const real *drho, __global vec *pos_pre,
                                   __global vec *vel_pre, __global real *rho_pre,
                                   __global real *press) {
  const uint i = get_global_id(0);
  if (i >= counters[C_NACTIVE]) return;
  const real hdt = (real)0.5 * state[S_DT];
  const real r0 = rho[i];
  rho_pre[i] = r0;
  real r = r0 + hdt * drho[i];
  if ((code[i] & TYPE_MASK) == T_FLUID) {
    const vec p0 = pos[i], v0 = vel[i];
    pos_pre[i] = p0;
    vel_pre[i] = v0;
    vel[i] = v0 + hdt * ace[i];
    pos[i] = periodic_wrap(p0 + hdt * v0);
  } else {
    r = RMAX(r, RHO0);
  }
  rho[i] = r;
  press[i] = eos_pressure(r);
}

__kernel void symplectic_corrector(__global uint *counters, __global const real *state,
                                   __global vec *pos, __global vec *vel, __global real *rho,
                                   __global uint *code, __global const vec *ace,
                                   __global const real *drho, __global const vec *pos_pre,
                                   __global const vec *vel_pre, __global const real *rho_pre
#if SHIFTING
                                   ,
                                   __global const vec *shift
#endif
) {
  const uint i = get_global_id(0);
  if (i >= counters[C_NACTIVE]) return;
  const real dt = state[S_DT];
  const real e = -drho[i] / rho[i] * dt;
  real r = rho_pre[i] * ((real)2 - e) / ((real)2 + e);
  if ((code[i] & TYPE_MASK) == T_FLUID) {
    const vec v0 = vel_pre[i];
    const vec v = v0 + dt * ace[i];
    vec p = pos_pre[i] + ((real)0.5 * dt) * (v0 + v);
#if SHIFTING
    p += (-SHIFT_A * H * RSQRT(VDOT(v, v)) * dt) * shift[i];
#endif
    p = periodic_wrap(p);
    vel[i] = v;
    pos[i] = p;
    rho[i] = r;
    check_fluid(i, p, v, r, code, counters);
  } else {
    rho[i] = RMAX(r, RHO0);
  }
}
#endif

#if INTEGRATOR_VERLET
__kernel void verlet_update(__global uint *counters, __global const real *state,
                            __global vec *pos, __global vec *vel, __global real *rho,
                            __global uint *code, __global const vec *ace,
                            __global const real *drho, __global vec *velm1,
                            __global real *rhom1
#if SHIFTING
                            ,
                            __global const vec *shift
#endif
) {
  const uint i = get_global_id(0);
  if (i >= counters[C_NACTIVE]) return;
  const real dt = state[S_DT];
  const bool euler = (counters[C_STEP] % VERLET_STEPS) == 0;
  const real r = rho[i];
  real rn = euler ? r + dt * drho[i] : rhom1[i] + (real)2 * dt * drho[i];
  rhom1[i] = r;
  if ((code[i] & TYPE_MASK) == T_FLUID) {
    const vec v = vel[i], a = ace[i];
    const vec vn = euler ? v + dt * a : velm1[i] + ((real)2 * dt) * a;
    vec p = pos[i] + dt * v + ((real)0.5 * dt * dt) * a;
#if SHIFTING
    p += (-SHIFT_A * H * RSQRT(VDOT(v, v)) * dt) * shift[i];
#endif
    p = periodic_wrap(p);
    velm1[i] = v;
    vel[i] = vn;
    pos[i] = p;
    rho[i] = rn;
    check_fluid(i, p, vn, rn, code, counters);
  } else {
    rho[i] = RMAX(rn, RHO0);
  }
}
#endif
