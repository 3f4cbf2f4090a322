/* Kernel interpolation at fixed points (point probes, water-level gauges): for each point
 * the sums over fluid neighbours of V W, V W p and V W v; the host divides (Shepard) and
 * drops points whose kernel sum is below the probe's cut-off. */

__kernel void interpolate_points(const uint npts, __global const vec *pts,
                                 __global const uint *counters, __global const vec *pos,
                                 __global const vec *vel, __global const real *rho,
                                 __global const uint *code,
                                 __global const uint *begin, __global real *out) {
  const uint k = get_global_id(0);
  if (k >= npts) return;
  const vec pa = pts[k];
  real ws = 0, wp = 0;
  vec wv = (vec)(0);
  const uint c = cell_of(pa);
  if (c < NCELLS) {
    FOR_NEIGHBOUR_RANGES(c, jb, je)
        for (uint j = jb; j < je; j++) {
          if ((code[j] & TYPE_MASK) != T_FLUID) continue;
          const vec dx = pa - pos[j];
          const real rr2 = dot(dx, dx);
          if (rr2 >= SUPPORT2) continue;
          const real w = kernel_w(rr2) * MASS_F / rho[j];
          ws += w;
          wp += w * eos_pressure(rho[j]);
          wv += w * vel[j];
        }
    END_NEIGHBOUR_RANGES
  }
  __global real *o = out + k * PROBE_STRIDE;
  o[0] = ws;
  o[1] = wp;
  o[2] = wv.x;
  o[3] = wv.y;
#if DIM == 3
  o[4] = wv.z;
#endif
}
