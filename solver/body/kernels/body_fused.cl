/* Build defines: CELL_QUADRATURE, CFL, DT_HUGE, HAS_CLAMP_MOTION, S_DT.
 * Uses: common.cl, reduce.cl, motion.cl, body.cl. */
/* The whole symplectic structure step, many steps per launch, in one work-group.
 * A structure-only scene of a few thousand particles (CSM3: 699) does little work per pass,
 * and launching the 8 kernels of a step (two deformation and force passes, the two-stage dt
 * reduction, predictor, corrector) costs more than the passes themselves on PoCL. Here the
 * passes are separated by work-group barriers instead of launches; each runs the same
 * per-particle functions as the separate kernels (body.cl, motion.cl, reduce.cl), so
 * both paths give the same numbers bit for bit. The local size must be a power of two. */

#if HAS_CLAMP_MOTION
#define FUSED_MOTION_ARGS \
  , __global const int *smotion, __global const real *mtab, __global const real *mser
#define MOVE_CLAMPS(which)                                                                      \
  do {                                                                                          \
    const real tm = motion_time(state, which);                                                  \
    for (uint a = lid; a < ns; a += nl) clamp_motion_at(a, tm, smotion, x0, mtab, mser, x, v);  \
    barrier(CLK_GLOBAL_MEM_FENCE);                                                              \
  } while (0)
#else
#define FUSED_MOTION_ARGS
#define MOVE_CLAMPS(which)
#endif

#if CELL_QUADRATURE
#define CELL_PASSES                                                                             \
  do {                                                                                          \
    for (uint a = lid; a < ns; a += nl) strain_gradient_at(a, GRADIENT_PASS);                   \
    barrier(CLK_GLOBAL_MEM_FENCE);                                                              \
    for (uint a = lid; a < ns; a += nl) cell_stress_at(a, CELL_STRESS_PASS);                    \
    barrier(CLK_GLOBAL_MEM_FENCE);                                                              \
  } while (0)
#else
#define CELL_PASSES
#endif

/* The forces pass: F and P L of every particle, then its forces (x0 is the reference
 * configuration, also read by the clamps' motion). */
#define FORCE_PASS(dtmin)                                                                       \
  do {                                                                                          \
    for (uint a = lid; a < ns; a += nl)                                                         \
      deformation_at(a, x, xlo, pstart, pj, pgw, lcorr, sflag, mats, fdef, pl PSHIFT_PASS);     \
    barrier(CLK_GLOBAL_MEM_FENCE);                                                              \
    CELL_PASSES;                                                                                \
    for (uint a = lid; a < ns; a += nl) dtmin = fmin(dtmin, forces_at(a, FORCES_PASS));         \
    barrier(CLK_GLOBAL_MEM_FENCE);                                                              \
  } while (0)

__kernel void tl_steps(const uint nsteps, const uint ns, __global const vec *x0,
                       __global vec *x, __global vec *xlo, __global vec *v,
                       __global const uint *pstart,
                       __global const uint *pj, __global const vec *pgw,
                       __global const real *phg, __global const mat *lcorr,
                       __global const uint *sflag, __global const real *mats,
                       __global mat *fdef, __global mat *pl, __global vec *acc,
                       __global vec *x_pre, __global vec *xlo_pre, __global vec *v_pre,
                       __global real *state,
                       __global uint *counters,
                       __local real *tmp PSHIFT_ARG PGR_ARG QGRAD_ARG FUSED_MOTION_ARGS) {
  const uint lid = get_local_id(0), nl = get_local_size(0);
  for (uint k = 0; k < nsteps; k++) {
    real dtmin = DT_HUGE;
    FORCE_PASS(dtmin);
    dtmin = workgroup_min(dtmin, tmp);
    if (lid == 0) commit_dt(CFL * dtmin, state, counters);
    barrier(CLK_GLOBAL_MEM_FENCE | CLK_LOCAL_MEM_FENCE);
    const real dt = state[S_DT];
    for (uint a = lid; a < ns; a += nl)
      predict_at(a, (real)0.5 * dt, sflag, x, xlo, v, acc, x_pre, xlo_pre, v_pre);
    barrier(CLK_GLOBAL_MEM_FENCE);
    MOVE_CLAMPS(1);
    real unused = DT_HUGE;
    FORCE_PASS(unused);
    for (uint a = lid; a < ns; a += nl)
      correct_at(a, dt, sflag, x, xlo, v, acc, x_pre, xlo_pre, v_pre, fdef, counters);
    barrier(CLK_GLOBAL_MEM_FENCE);
    MOVE_CLAMPS(2);
  }
}
