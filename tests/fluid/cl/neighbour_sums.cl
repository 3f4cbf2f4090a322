/* Test kernel: what the cell scan finds for each particle, and the kernel sums over it. */
__kernel void neighbour_sums(__global const uint *counters, __global const vec *pos,
                             __global const uint *id, __global const uint *pcell,
                             __global const uint *begin, __global uint *count,
                             __global ulong *idsum, __global real *wsum, __global real *mom) {
  const uint i = get_global_id(0);
  if (i >= counters[C_NACTIVE]) return;
  const vec pa = pos[i];
  const uint c = pcell[i];
  uint n = 0;
  ulong s = 0;
  real w = kernel_w((real)0) * VOL;
  real m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  FOR_NEIGHBOUR_RANGES(c, jb, je)
      for (uint j = jb; j < je; j++) {
        if (j == i) continue;
        const vec dx = pa - pos[j];
        const real rr2 = dot(dx, dx);
        if (rr2 >= SUPPORT2) continue;
        n++;
        s += id[j];
        w += kernel_w(rr2) * VOL;
        const vec gw = kernel_fk(rr2) * dx;
        real a[3] = {dx.x, dx.y, 0}, b[3] = {gw.x, gw.y, 0};
#if DIM == 3
        a[2] = dx.z;
        b[2] = gw.z;
#endif
        for (int p = 0; p < DIM; p++)
          for (int q = 0; q < DIM; q++) m[p * DIM + q] += VOL * a[p] * b[q];
      }
  END_NEIGHBOUR_RANGES
  const uint k = id[i];
  count[k] = n;
  idsum[k] = s;
  wsum[k] = w;
  for (int p = 0; p < DIM * DIM; p++) mom[k * DIM * DIM + p] = m[p];
}
