/* Build defines: BOUND_FORCE, C0, CODE_SHIFT, CONT_CORRECTED, COUPLED, C_NACTIVE, DDT_COEF,
 * DDT_FOURTAKAS, DDT_MOLTENI, DIM, ETA2, F_INOUT, F_LOAD, GRAVITY_VERTICAL, GRAV_X, GRAV_Y,
 * GRAV_Z, H, HAS_INOUT, INV_B_EOS, INV_GAMMA, INV_H, INV_W_DP, KERNEL_AD, KERNEL_CUBIC,
 * KERNEL_FK0, KERNEL_WENDLAND, MASS_F, MDBC, N_PARTICLES, RHO0, SHIFTING, SHIFT_TFS,
 * SH_NO_BOUNDARIES, SH_NO_FIXED, SPS_BLIN, SPS_SMAG, SUPPORT2, TAU_N, TYPE_MASK, T_BODY,
 * T_BOUND, T_FLUID, USE_DOUBLE, VISCO_ARTIFICIAL, VISCO_LAMINAR, VISCO_SPS, VISC_ALPHA,
 * VISC_NU.
 * Uses: common.cl, cells.cl. */
/* Fluid interaction: continuity, momentum, viscosity and density diffusion for every active
 * particle over the neighbouring cells (3 contiguous rows in 2D, 9 in 3D). Boundary and
 * structure particles are dynamic boundaries here: they take the continuity sum over fluid
 * neighbours only; their momentum is not solved in this kernel. A boundary particle's ace
 * is the fluid's force on it per fluid particle mass (BOUND_FORCE scenes only), never used to
 * move it.
 *
 * The pair terms are written once for NEIGHBOUR_LANES neighbours at a time. With 1 (GPUs) a
 * work-item takes its neighbours one by one and skips those outside the support. With 8 (CPU
 * devices) it takes 8 consecutive particles of a cell row as one SIMD vector and masks the
 * lanes outside the support or the row: PoCL cannot vectorise across work-items whose
 * neighbour loops differ in length, so without this every pair runs on scalar instructions
 * (see solver/tools/bench_ceiling.py). */

#ifndef NEIGHBOUR_LANES
#define NEIGHBOUR_LANES 1
#endif

#if NEIGHBOUR_LANES == 1
typedef real realv;
typedef uint uintv;
typedef int maskv;
#define UMASK(m) (m)
#define ANY(m) (m)
#define HSUM(v) (v)
#define HMAX(v) (v)
#define HMIN(v) (v)
#define VSQRT(x) RSQRT(x)
#elif NEIGHBOUR_LANES == 8
typedef real8 realv;
typedef uint8 uintv;
#if USE_DOUBLE
typedef long8 maskv;
#define UMASK(m) convert_long8(m) /* uint8 comparisons give int8; double8 selects need long8 */
#else
typedef int8 maskv;
#define UMASK(m) (m)
#endif
/* any() and sqrt() on vectors also stay library calls; clang's builtins (where it has them)
 * are single instructions */
#if defined(__has_builtin) && __has_builtin(__builtin_reduce_or)
#define ANY(m) (__builtin_reduce_or(m) < 0)
#else
#define ANY(m) any(m)
#endif
#define HSUM4(v) ((v).s0 + (v).s1 + (v).s2 + (v).s3)
#define HSUM(v) HSUM4((v).lo + (v).hi)
#define HMAX(v) hmax8(v)
#define HMIN(v) hmin8(v)
#if defined(__has_builtin) && __has_builtin(__builtin_elementwise_sqrt)
#define VSQRT(x) __builtin_elementwise_sqrt(x)
#elif defined(__clang__) && defined(__AVX__) && !USE_DOUBLE
#define VSQRT(x) __builtin_ia32_sqrtps256(x)
#elif defined(__clang__) && defined(__AVX__)
#define VSQRT(x) ((real8)(__builtin_ia32_sqrtpd256((x).lo), __builtin_ia32_sqrtpd256((x).hi)))
#else
#define VSQRT(x) sqrt(x)
#endif
/* vload8/vload16 stay calls into PoCL's kernel library; clang's unaligned vector types give
 * plain (unaligned) vector loads */
#if defined(__clang__)
typedef real8 __attribute__((aligned(sizeof(real)))) real8u;
typedef real16 __attribute__((aligned(sizeof(real)))) real16u;
typedef uint8 __attribute__((aligned(4))) uint8u;
#define LOAD8(p) (*(__global const real8u *)(p))
#define LOAD16(p) (*(__global const real16u *)(p))
#define LOAD8U(p) (*(__global const uint8u *)(p))
#else
#define LOAD8(p) vload8(0, p)
#define LOAD16(p) vload16(0, p)
#define LOAD8U(p) vload8(0, p)
#endif
inline real hmax8(const real8 v) {
  const real4 a = RMAX(v.lo, v.hi);
  const real2 b = RMAX(a.lo, a.hi);
  return RMAX(b.x, b.y);
}
inline real hmin8(const real8 v) {
  const real4 a = RMIN(v.lo, v.hi);
  const real2 b = RMIN(a.lo, a.hi);
  return RMIN(b.x, b.y);
}
#else
#error "NEIGHBOUR_LANES must be 1 or 8"
#endif
#define ZERO ((realv)(0))

#if NEIGHBOUR_LANES == 1
#define kernel_w_v kernel_w
#else
DEFINE_KERNEL_FUNCTIONS(realv, VSQRT, _v)
#endif

/* Fk without its constant factor KERNEL_FK_SCALE: every sum of the pair loop is linear in Fk
 * (and in the fluid particle mass), so the factor multiplies the sums once, at the end. */
#if KERNEL_WENDLAND
#define KERNEL_FK_SCALE KERNEL_FK0
inline realv kernel_fk_shape(const realv rr2) {
  const realv w = (real)1 - VSQRT(rr2) * ((real)0.5 * INV_H);
  return w * w * w;
}
#else
#define KERNEL_FK_SCALE (KERNEL_AD * INV_H * INV_H)
inline realv kernel_fk_shape(const realv rr2) {
  const realv q = VSQRT(rr2) * INV_H;
  const realv w = (real)2 - q;
  return q < (real)1 ? (real)-3 + (real)2.25 * q : (real)-0.75 * w * w / q;
}
#endif

#if COUPLED
#define INTERACT_BODY , __global const real *body_ratio
#define INTERACT_BODY_PASS , body_ratio
#else
#define INTERACT_BODY
#define INTERACT_BODY_PASS
#endif
/* Particle shifting (SHIFTING: the neighbours it sums, SH_* codes): each fluid particle's
 * concentration gradient grad C = sum V_b grad W_ab, or 0 where its position divergence
 * sum V_b x_ba . grad W_ab is below SHIFT_TFS (a free surface; Lind et al. 2012, JCP 231),
 * for the integrator's dr = -A h |u| dt grad C (integrate.cl; DualSPHysics' Shifting). */
/* Full shifting's div r sums V_b x_ab . grad W over every neighbour: tr M of the corrected
 * continuity, which then gives it (one set of sums fewer). */
#if SHIFTING && CONT_CORRECTED && SHIFTING != SH_NO_BOUNDARIES && SHIFTING != SH_NO_FIXED
#define DIVR_FROM_M 1
#if DIM == 3
#define DIVR_SUM (HSUM(cmxx) + HSUM(cmyy) + HSUM(cmzz))
#else
#define DIVR_SUM (HSUM(cmxx) + HSUM(cmzz))
#endif
#else
#define DIVR_FROM_M 0
#define DIVR_SUM HSUM(divr)
#endif
#if SHIFTING
#define INTERACT_SHIFT , __global vec *shift
#define INTERACT_SHIFT_PASS , shift
#else
#define INTERACT_SHIFT
#define INTERACT_SHIFT_PASS
#endif
/* mDBC (mdbc.cl): the neighbours' velocities as the fluid sees them (vseen: an mDBC wall's
 * mirrored velocity, every other particle's own) */
#if MDBC
#define INTERACT_MDBC , __global const vec *vseen
#define INTERACT_MDBC_PASS , vseen
#define VEL_NB vseen
#else
#define INTERACT_MDBC
#define INTERACT_MDBC_PASS
#define VEL_NB vel
#endif
/* Laminar + SPS turbulence (VISCO_SPS; Dalrymple & Rogers 2006, DualSPHysics' ViscoTreatment
 * 2): each fluid particle carries its sub-particle stress over its density, tau (TAU_N
 * components, component-major: component k of particle i at tau[k N_PARTICLES + i]; 2D xx,
 * xz, zz; 3D xx, xy, xz, yy, yz, zz; 0 at every other particle), made by sps_tau from the
 * velocity gradient of the evaluation before. The momentum takes sum m_b (tau_a + tau_b) .
 * grad W_ab, and the pass sums this evaluation's velocity gradient into sps_grad (same
 * layout; the off-diagonal ones du_i/dx_j + du_j/dx_i). */
#if VISCO_SPS
#define INTERACT_SPS , __global const real *tau, __global real *sps_grad
#define INTERACT_SPS_PASS , tau, sps_grad
#if NEIGHBOUR_LANES == 1
#define TAU_NB(k) tau[(k) * N_PARTICLES + j]
#else
#define TAU_NB(k) LOAD8(tau + (k) * N_PARTICLES + j)
#endif
#else
#define INTERACT_SPS
#define INTERACT_SPS_PASS
#endif
#define INTERACT_PARAMS                                                                    \
  __global const uint *counters, __global const vec *pos, __global const vec *vel,         \
      __global const real *rho, __global const real *press, __global const uint *code,     \
      __global const uint *pcell, __global const uint *begin, __global vec *ace,           \
      __global real *drho,                                                                 \
      __global real *dtlim INTERACT_BODY INTERACT_SHIFT INTERACT_MDBC INTERACT_SPS
#define INTERACT_PASS                                                                      \
  counters, pos, vel, rho, press, code, pcell, begin, ace, drho, dtlim INTERACT_BODY_PASS     \
      INTERACT_SHIFT_PASS INTERACT_MDBC_PASS INTERACT_SPS_PASS

#if CONT_CORRECTED
/* CONT_CORRECTED: the continuity's sum, as the plain tr G it replaces (drho = scale rho_a
 * arc), from the corrected divergence: scale arc = -tr(G M^-1) (the scale cancels in G
 * M^-1). Where M is far from -I (det(scale M) below CONT_DET_MIN: a free surface, a
 * particle with few neighbours) the plain sum stays. */
#define CONT_DET_MIN ((real)0.25)
inline real corrected_arc(const real arc, const real scale, const real gxx, const real gxz,
                          const real gzx, const real gzz, const real mxx, const real mxz,
                          const real mzz
#if DIM == 3
                          ,
                          const real gxy, const real gyx, const real gyy, const real gyz,
                          const real gzy, const real mxy, const real myy, const real myz
#endif
) {
#if DIM == 3
  /* M^-1 = adj(M) / det M, M symmetric */
  const real axx = myy * mzz - myz * myz, axy = mxz * myz - mxy * mzz;
  const real axz = mxy * myz - mxz * myy, ayy = mxx * mzz - mxz * mxz;
  const real ayz = mxy * mxz - mxx * myz, azz = mxx * myy - mxy * mxy;
  const real det = mxx * axx + mxy * axy + mxz * axz;
  const real s3 = scale * scale * scale;
  /* det(scale M) = -s3 det M near -I is +1 for a full support (M ~ -I / scale) */
  if (-s3 * det < CONT_DET_MIN) return arc;
  const real tr = gxx * axx + gxy * axy + gxz * axz + gyx * axy + gyy * ayy + gyz * ayz +
                  gzx * axz + gzy * ayz + gzz * azz;
  return -tr / (det * scale);
#else
  const real det = mxx * mzz - mxz * mxz;
  if (scale * scale * det < CONT_DET_MIN) return arc;
  const real tr = gxx * mzz - gxz * mxz - gzx * mxz + gzz * mxx;
  return -tr / (det * scale);
#endif
}
#endif

/* with_dt: also each particle's time-step limit (dtlim), which only a step's first
 * interaction needs (the step's dt is reduced from it); a constant at each call, so the
 * second pass (interact_fluid_nodt) compiles without the viscous maxima and the limits. */
inline void interact(INTERACT_PARAMS, const bool with_dt) {
  const uint i = get_global_id(0);
  if (i >= counters[C_NACTIVE]) return;
  const vec pa = pos[i], va = vel[i];
  const real rhoa = rho[i], pra = press[i];
  const real inv_rhoa = (real)1 / rhoa;
  const uint codea = code[i];
#if HAS_INOUT
  /* an inlet/outlet buffer particle: fluid to its neighbours, its own state imposed
   * (inout.cl), so nothing of its own is summed */
  if (codea & F_INOUT) {
    ace[i] = (vec)(0);
    drho[i] = (real)0;
    if (with_dt) dtlim[i] = H / C0;
#if SHIFTING
    shift[i] = (vec)(0);
#endif
    return;
  }
#endif
  const bool fa = (codea & TYPE_MASK) == T_FLUID;
  /* A structure particle takes the fluid's pressure and viscous force on it (the exact
   * reaction of what the fluid feels from it), from its fluid neighbours only. */
  const bool sa = COUPLED && (codea & TYPE_MASK) == T_BODY;
  /* The boundary particles of a body_force probe's rigid mk take that sum too: the load the
   * probe adds up (only those particles, only in such scenes). */
  const bool ba = BOUND_FORCE && (codea & F_LOAD);
  const uint c = pcell[i];
#if KERNEL_CUBIC
  const real tens_a = pra / (rhoa * rhoa) * (pra > (real)0 ? (real)0.01 : (real)-0.2);
#endif
  realv accx = ZERO, accz = ZERO, ddt = ZERO, visc_hi = ZERO, visc_lo = ZERO;
#if !CONT_CORRECTED
  realv arc = ZERO; /* the corrected continuity takes it as tr G */
#endif
#if DIM == 3
  realv accy = ZERO;
#endif
#if VISCO_SPS
  /* the particle's own stress (0 unless fluid) and its velocity gradient's sums */
  const real ta0 = tau[i], ta1 = tau[N_PARTICLES + i], ta2 = tau[2 * N_PARTICLES + i];
  realv g0 = ZERO, g1 = ZERO, g2 = ZERO;
#if DIM == 3
  const real ta3 = tau[3 * N_PARTICLES + i], ta4 = tau[4 * N_PARTICLES + i];
  const real ta5 = tau[5 * N_PARTICLES + i];
  realv g3 = ZERO, g4 = ZERO, g5 = ZERO;
#endif
#endif
#if CONT_CORRECTED
  /* the velocity divergence through the kernel-gradient correction: G = sum V_b (u_a - u_b)
   * (x) grad W and M = sum V_b (x_a - x_b) (x) grad W (symmetric: grad W is along x_ab) over
   * every neighbour; div u = tr(G M^-1), exact for a linear velocity on any arrangement. The
   * plain sum (tr G) misses the expansion of a sheared, disordered fluid (docs/
   * open-boundaries.md, "Fluid volume"). */
  realv cgxx = ZERO, cgxz = ZERO, cgzx = ZERO, cgzz = ZERO, cmxx = ZERO, cmxz = ZERO, cmzz = ZERO;
#if DIM == 3
  realv cgxy = ZERO, cgyx = ZERO, cgyy = ZERO, cgyz = ZERO, cgzy = ZERO;
  realv cmxy = ZERO, cmyy = ZERO, cmyz = ZERO;
#endif
#endif
#if SHIFTING
  realv shx = ZERO, shz = ZERO;
#if !DIVR_FROM_M
  realv divr = ZERO;
#endif
#if DIM == 3
  realv shy = ZERO;
#endif
#endif
#if NEIGHBOUR_LANES > 1
  const uintv lane = (uintv)(0, 1, 2, 3, 4, 5, 6, 7);
  /* 8 particles from j0, or the arrays' last 8 where fewer remain (the host uses lanes only
   * when there are at least 8): never read past the arrays; lanes outside [j0, je) masked */
#endif
  FOR_NEIGHBOUR_RANGES(c, jb, je)
      for (uint j0 = jb; j0 < je; j0 += NEIGHBOUR_LANES) {
#if NEIGHBOUR_LANES == 1
        const uint j = j0;
        const vec pb = pos[j], vb = VEL_NB[j];
        const realv xb = NB_X(pb.x), zb = VZ(pb), vxb = vb.x, vzb = VZ(vb);
#if DIM == 3
        const realv yb = NB_Y(pb.y), vyb = vb.y;
#endif
        const realv rhob = rho[j], prb = press[j];
        const uintv codeb = code[j];
        const maskv in_row = 1;
#else
        const uint j = j0 < N_PARTICLES - NEIGHBOUR_LANES ? j0 : N_PARTICLES - NEIGHBOUR_LANES;
        const uintv jl = j + lane;
        const maskv in_row = UMASK((jl >= j0) & (jl < je));
        __global const real *pp = (__global const real *)(pos + j);
        __global const real *vp = (__global const real *)(VEL_NB + j);
#if DIM == 2
        const real16 p16 = LOAD16(pp), v16 = LOAD16(vp);
        const realv xb = NB_X(p16.even), zb = p16.odd, vxb = v16.even, vzb = v16.odd;
#else
        const real16 p0 = LOAD16(pp), p1 = LOAD16(pp + 16);
        const real16 v0 = LOAD16(vp), v1 = LOAD16(vp + 16);
        const realv xb = NB_X((realv)(p0.s048c, p1.s048c));
        const realv yb = NB_Y((realv)(p0.s159d, p1.s159d));
        const realv zb = (realv)(p0.s26ae, p1.s26ae);
        const realv vxb = (realv)(v0.s048c, v1.s048c), vyb = (realv)(v0.s159d, v1.s159d);
        const realv vzb = (realv)(v0.s26ae, v1.s26ae);
#endif
        const realv rhob = LOAD8(rho + j), prb = LOAD8(press + j);
        const uintv codeb = LOAD8U(code + j);
#endif
        const realv dx = pa.x - xb, dz = VZ(pa) - zb;
#if DIM == 3
        const realv dy = pa.y - yb;
        const realv rr2 = dx * dx + dy * dy + dz * dz;
#else
        const realv rr2 = dx * dx + dz * dz;
#endif
        const maskv fb = UMASK((codeb & TYPE_MASK) == T_FLUID);
        /* the particle itself (and one at its very position) need no mask: x_ab = 0 zeroes
         * every term below */
        maskv m = in_row & (rr2 < SUPPORT2);
        if (!fa) m &= fb;
        if (!ANY(m)) continue;
        /* lanes outside: Fk = 0 zeroes every term below (all of them carry grad W) */
        const realv fk = m ? kernel_fk_shape(rr2) : ZERO;
        const realv gwx = fk * dx, gwz = fk * dz;
        const realv dvx = va.x - vxb, dvz = VZ(va) - vzb;
#if DIM == 3
        const realv gwy = fk * dy, dvy = va.y - vyb;
        const realv dv_gw = dvx * gwx + dvy * gwy + dvz * gwz;
        const realv dvdx = dvx * dx + dvy * dy + dvz * dz;
        const realv dx_gw = dx * gwx + dy * gwy + dz * gwz;
#else
        const realv dv_gw = dvx * gwx + dvz * gwz;
        const realv dvdx = dvx * dx + dvz * dz;
        const realv dx_gw = dx * gwx + dz * gwz;
#endif
        const realv inv_rhob = (real)1 / rhob;
#if VISCO_ARTIFICIAL
        /* one division gives both 1 / (r^2 + eta^2) and the viscosity's 1 / (rho_a + rho_b) */
        const realv rsum = rhoa + rhob;
        const realv q_av = (real)1 / ((rr2 + ETA2) * rsum);
        const realv inv_r2e = q_av * rsum;
#else
        const realv inv_r2e = (real)1 / (rr2 + ETA2);
#endif
#if CONT_CORRECTED
        {
          /* V_b grad W; tr G is the plain sum (arc): one set of sums for both, and for every
           * particle; M only for fluid */
          const realv vgx = inv_rhob * gwx, vgz = inv_rhob * gwz;
          cgxx += dvx * vgx;
          cgxz += dvx * vgz;
          cgzx += dvz * vgx;
          cgzz += dvz * vgz;
#if DIM == 3
          const realv vgy = inv_rhob * gwy;
          cgxy += dvx * vgy;
          cgyx += dvy * vgx;
          cgyy += dvy * vgy;
          cgyz += dvy * vgz;
          cgzy += dvz * vgy;
#endif
          if (fa) {
            cmxx += dx * vgx;
            cmxz += dx * vgz;
            cmzz += dz * vgz;
#if DIM == 3
            cmxy += dx * vgy;
            cmyy += dy * vgy;
            cmyz += dy * vgz;
#endif
          }
        }
#else
        arc += inv_rhob * dv_gw;
#endif
#if SHIFTING
        if (fa) {
#if SHIFTING == SH_NO_BOUNDARIES
          const realv vs = fb ? inv_rhob : ZERO;
#elif SHIFTING == SH_NO_FIXED
          const realv vs = UMASK((codeb & TYPE_MASK) != T_BOUND) ? inv_rhob : ZERO;
#else
          const realv vs = inv_rhob;
#endif
          shx += vs * gwx;
          shz += vs * gwz;
#if DIM == 3
          shy += vs * gwy;
#endif
#if !DIVR_FROM_M
          divr += vs * dx_gw;
#endif
        }
#endif
        const realv dot_rr2 = dvdx * inv_r2e;
        /* the largest |dot_rr2| as the largest and the smallest value: one select, no abs */
        if (with_dt) {
          const realv dot_m = m ? dot_rr2 : ZERO;
          visc_hi = RMAX(visc_hi, dot_m);
          visc_lo = RMIN(visc_lo, dot_m);
        }
        if (fa || sa || ba) {
          realv pi = (pra + prb) * inv_rhoa * inv_rhob;
#if KERNEL_CUBIC
          realv fab = kernel_w_v(rr2) * INV_W_DP;
          fab *= fab;
          fab *= fab;
          pi += fab * (tens_a + prb * inv_rhob * inv_rhob *
                                    (prb > (real)0 ? (realv)((real)0.01) : (realv)((real)-0.2)));
#endif
#if VISCO_ARTIFICIAL
          pi -= ((real)2 * VISC_ALPHA * C0 * H) * RMIN(dvdx, ZERO) * q_av; /* approaching only */
#endif
          accx -= pi * gwx;
          accz -= pi * gwz;
#if DIM == 3
          accy -= pi * gwy;
#endif
#if VISCO_LAMINAR
          const realv lam = ((real)4 * VISC_NU) * dx_gw * inv_r2e / (rhoa + rhob);
          accx += lam * dvx;
          accz += lam * dvz;
#if DIM == 3
          accy += lam * dvy;
#endif
#endif
#if VISCO_SPS
          /* tau_b is 0 at every neighbour that is not fluid (sps_tau) */
#if DIM == 3
          const realv s0 = ta0 + TAU_NB(0), s1 = ta1 + TAU_NB(1), s2 = ta2 + TAU_NB(2);
          const realv s3 = ta3 + TAU_NB(3), s4 = ta4 + TAU_NB(4), s5 = ta5 + TAU_NB(5);
          accx += s0 * gwx + s1 * gwy + s2 * gwz;
          accy += s1 * gwx + s3 * gwy + s4 * gwz;
          accz += s2 * gwx + s4 * gwy + s5 * gwz;
          if (fa) { /* grad u = sum V_b (u_b - u_a) (x) grad W, V_b = m / rho_b */
            const realv ux = -dvx * inv_rhob, uy = -dvy * inv_rhob, uz = -dvz * inv_rhob;
            g0 += ux * gwx;
            g1 += ux * gwy + uy * gwx;
            g2 += ux * gwz + uz * gwx;
            g3 += uy * gwy;
            g4 += uy * gwz + uz * gwy;
            g5 += uz * gwz;
          }
#else
          const realv s0 = ta0 + TAU_NB(0), s1 = ta1 + TAU_NB(1), s2 = ta2 + TAU_NB(2);
          accx += s0 * gwx + s1 * gwz;
          accz += s1 * gwx + s2 * gwz;
          if (fa) {
            const realv ux = -dvx * inv_rhob, uz = -dvz * inv_rhob;
            g0 += ux * gwx;
            g1 += ux * gwz + uz * gwx;
            g2 += uz * gwz;
          }
#endif
#endif
#if DDT_MOLTENI
          if (fa) ddt += fb ? (rhoa * inv_rhob - (real)1) * dx_gw * inv_r2e : ZERO;
#elif DDT_FOURTAKAS
          if (fa) {
            /* x = rho0 |g| (z_a - z_b) / B, its constants folded (gravity along z alone: one
             * product) */
#if GRAVITY_VERTICAL
            const realv x = (-(GRAV_Z) * RHO0 * INV_B_EOS) * dz;
#elif DIM == 3
            const realv x = (-RHO0 * INV_B_EOS) * (GRAV_X * dx + GRAV_Y * dy + GRAV_Z * dz);
#else
            const realv x = (-RHO0 * INV_B_EOS) * (GRAV_X * dx + GRAV_Z * dz);
#endif
            /* rho0 [(1 + x)^(1/gamma) - 1] with x < 1e-3 over a kernel support: its
             * second-order expansion equals it to round-off, without a pow. */
            const realv rhoh = x * ((RHO0 * INV_GAMMA) +
                                    (RHO0 * INV_GAMMA * (real)0.5 * (INV_GAMMA - (real)1)) * x);
            ddt += fb ? ((rhob - rhoa) - rhoh) * dx_gw * inv_r2e * inv_rhob : ZERO;
          }
#endif
        }
      }
  END_NEIGHBOUR_RANGES
  const real scale = MASS_F * KERNEL_FK_SCALE;
#if DIM == 3
  const vec acc = scale * (vec)(HSUM(accx), HSUM(accy), HSUM(accz), (real)0);
#else
  const vec acc = scale * (vec)(HSUM(accx), HSUM(accz));
#endif
#if CONT_CORRECTED
#if DIM == 3
  const real arc_sum = HSUM(cgxx) + HSUM(cgyy) + HSUM(cgzz);
#else
  const real arc_sum = HSUM(cgxx) + HSUM(cgzz);
#endif
  drho[i] = scale * (rhoa * (fa ? corrected_arc(arc_sum, scale, HSUM(cgxx), HSUM(cgxz),
                                                HSUM(cgzx), HSUM(cgzz), HSUM(cmxx),
                                                HSUM(cmxz), HSUM(cmzz)
#if DIM == 3
                                                ,
                                                HSUM(cgxy), HSUM(cgyx), HSUM(cgyy),
                                                HSUM(cgyz), HSUM(cgzy), HSUM(cmxy),
                                                HSUM(cmyy), HSUM(cmyz)
#endif
                                                    )
                                : arc_sum) +
                     DDT_COEF * HSUM(ddt));
#else
  drho[i] = scale * (rhoa * HSUM(arc) + DDT_COEF * HSUM(ddt));
#endif
#if VISCO_SPS
  sps_grad[i] = fa ? scale * HSUM(g0) : (real)0;
  sps_grad[N_PARTICLES + i] = fa ? scale * HSUM(g1) : (real)0;
  sps_grad[2 * N_PARTICLES + i] = fa ? scale * HSUM(g2) : (real)0;
#if DIM == 3
  sps_grad[3 * N_PARTICLES + i] = fa ? scale * HSUM(g3) : (real)0;
  sps_grad[4 * N_PARTICLES + i] = fa ? scale * HSUM(g4) : (real)0;
  sps_grad[5 * N_PARTICLES + i] = fa ? scale * HSUM(g5) : (real)0;
#endif
#endif
  const real dtcv = with_dt ? H / (C0 + H * RMAX(HMAX(visc_hi), -HMIN(visc_lo))) : (real)0;
#if SHIFTING
  if (fa) {
    /* div r = sum V_b x_ba . grad_a W_ab = -scale sum dx_gw / rho_b */
    const bool inner = -scale * DIVR_SUM >= SHIFT_TFS;
#if DIM == 3
    const vec gc = scale * (vec)(HSUM(shx), HSUM(shy), HSUM(shz), (real)0);
#else
    const vec gc = scale * (vec)(HSUM(shx), HSUM(shz));
#endif
    shift[i] = inner ? gc : (vec)(0);
  } else {
    shift[i] = (vec)(0); /* boundaries never shift; a defined value for every slot read */
  }
#endif
  if (fa) {
    const vec a = acc + gravity_vec();
    ace[i] = a;
    if (with_dt) {
      const real amag = RSQRT(VDOT(a, a));
      dtlim[i] = RMIN(RSQRT(H / RMAX(amag, (real)1e-30)), dtcv);
    }
  } else {
#if COUPLED
    ace[i] = sa ? body_ratio[codea >> CODE_SHIFT] * acc : (ba ? acc : (vec)(0));
#else
    ace[i] = ba ? acc : (vec)(0);
#endif
    if (with_dt) dtlim[i] = dtcv;
  }
}

__kernel void interact_fluid(INTERACT_PARAMS) { interact(INTERACT_PASS, true); }

#if VISCO_SPS
/* The SPS stress over density from the velocity gradient the last interaction summed, as
 * DualSPHysics computes it: |S| = sqrt(2 S:S), nu_t = (Cs dp)^2 |S| (SPS_SMAG), tau/rho =
 * [2 nu_t S - (2/3) nu_t div u I - (2/3) CI dp^2 |S|^2 I] / rho (SPS_BLIN); 0 at every
 * particle that is not fluid, which is what a fluid neighbour's sum reads there. */
__kernel void sps_tau(__global const uint *counters, __global const uint *code,
                      __global const real *rho, __global const real *sps_grad,
                      __global real *tau) {
  const uint i = get_global_id(0);
  if (i >= N_PARTICLES) return;
  const bool fluid = i < counters[C_NACTIVE] && (code[i] & TYPE_MASK) == T_FLUID;
  real t[TAU_N];
  for (uint k = 0; k < TAU_N; k++) t[k] = (real)0;
  if (fluid) {
    real g[TAU_N];
    for (uint k = 0; k < TAU_N; k++) g[k] = sps_grad[k * N_PARTICLES + i];
#if DIM == 3
    const real dxx = g[0], dxy = g[1], dxz = g[2], dyy = g[3], dyz = g[4], dzz = g[5];
    const real pow1 = dxx * dxx + dyy * dyy + dzz * dzz;
    const real prr = pow1 + pow1 + dxy * dxy + dxz * dxz + dyz * dyz;
    const real div_u = dxx + dyy + dzz;
#else
    const real dxx = g[0], dxz = g[1], dzz = g[2];
    const real pow1 = dxx * dxx + dzz * dzz;
    const real prr = pow1 + pow1 + dxz * dxz;
    const real div_u = dxx + dzz;
#endif
    const real nu_t = (real)SPS_SMAG * RSQRT(prr);
    const real sumsps = -((real)(2.0 / 3.0) * nu_t * div_u + (real)SPS_BLIN * prr);
    const real inv_rho = (real)1 / rho[i];
#if DIM == 3
    t[0] = inv_rho * ((real)2 * nu_t * dxx + sumsps);
    t[1] = inv_rho * nu_t * dxy;
    t[2] = inv_rho * nu_t * dxz;
    t[3] = inv_rho * ((real)2 * nu_t * dyy + sumsps);
    t[4] = inv_rho * nu_t * dyz;
    t[5] = inv_rho * ((real)2 * nu_t * dzz + sumsps);
#else
    t[0] = inv_rho * ((real)2 * nu_t * dxx + sumsps);
    t[1] = inv_rho * nu_t * dxz;
    t[2] = inv_rho * ((real)2 * nu_t * dzz + sumsps);
#endif
  }
  for (uint k = 0; k < TAU_N; k++) tau[k * N_PARTICLES + i] = t[k];
}
#endif

__kernel void interact_fluid_nodt(INTERACT_PARAMS) { interact(INTERACT_PASS, false); }
