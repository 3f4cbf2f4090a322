/* Build defines: C_NACTIVE, C_OUTPOS, DIM, DMAX_X, DMAX_Y, DMAX_Z, DMIN_X, DMIN_Y, DMIN_Z,
 * INTEGRATOR_VERLET, INV_CELL, INV_CELL_X, INV_CELL_Y, NB, NCELLS, NCX, NCY, NCZ,
 * N_PARTICLES, OUT_GONE, OUT_MASK, OUT_POS, PERIODIC_X, PERIODIC_Y, PERIOD_X, PERIOD_Y,
 * TAU_N, VISCO_SPS.
 * Uses: common.cl, eos.cl. */
/* Neighbour search: a cell linked list of cells of size 2h, particles sorted by cell.
 * A counting sort (count, scan, scatter) followed by a sort by particle id inside each cell
 * makes the order deterministic: the same state gives the same order on any device, which
 * is what restarts and precision comparisons need. Excluded particles go to cell NCELLS and
 * free slots (OUT_GONE: removed by an inlet/outlet zone, or spare) to NCELLS + 1, so the
 * active particles are always [0, nactive) and the free slots [begin[NCELLS + 1], n). */

/* Periodic fluid (PERIODIC_X, PERIODIC_Y in 3D): along a periodic axis the cell grid spans
 * exactly one period [DMIN, DMAX) in NCX (NCY) cells of width 1 / INV_CELL_X (_Y), at least
 * the support's 2h / NB; positions are wrapped into it after each update (periodic_wrap) and
 * a neighbour scan that runs past either end continues at the other, the neighbour's position
 * shifted by the period (NB_X, NB_Y, NB_POS: what a kernel adds to a neighbour's coordinates
 * inside FOR_NEIGHBOUR_RANGES). The grid has at least 2 NB + 1 cells along such an axis, so
 * no cell is scanned twice. */
/* p with its periodic coordinates brought into [DMIN, DMIN + period) (a prescribed motion
 * may carry a wall any number of periods along) */
inline vec periodic_wrap(vec p) {
#if PERIODIC_X
  if (p.x >= DMAX_X || p.x < DMIN_X) p.x -= PERIOD_X * RFLOOR((p.x - DMIN_X) / PERIOD_X);
  if (p.x >= DMAX_X) p.x = DMIN_X; /* rounding: p.x was a hair below a multiple of it */
#endif
#if PERIODIC_Y && DIM == 3
  if (p.y >= DMAX_Y || p.y < DMIN_Y) p.y -= PERIOD_Y * RFLOOR((p.y - DMIN_Y) / PERIOD_Y);
  if (p.y >= DMAX_Y) p.y = DMIN_Y;
#endif
  return p;
}

/* The cell holding p, or NCELLS when p lies outside the domain [DMIN, DMAX] (the cell grid
 * may reach a little past DMAX) or is not finite. Along a periodic axis p is wrapped. */
inline uint cell_of(vec p) {
  const real fx = RFLOOR((p.x - DMIN_X) * INV_CELL_X);
#if DIM == 2
  const real fz = RFLOOR((p.y - DMIN_Z) * INV_CELL);
  if (!(fx >= (real)0 && fx < (real)NCX && fz >= (real)0 && fz < (real)NCZ) ||
      p.x > DMAX_X || p.y > DMAX_Z)
    return NCELLS;
  return (uint)fx + (uint)NCX * (uint)fz;
#else
  const real fy = RFLOOR((p.y - DMIN_Y) * INV_CELL_Y);
  const real fz = RFLOOR((p.z - DMIN_Z) * INV_CELL);
  if (!(fx >= (real)0 && fx < (real)NCX && fy >= (real)0 && fy < (real)NCY && fz >= (real)0 &&
        fz < (real)NCZ) || p.x > DMAX_X || p.y > DMAX_Y || p.z > DMAX_Z)
    return NCELLS;
  return (uint)fx + (uint)NCX * ((uint)fy + (uint)NCY * (uint)fz);
#endif
}

/* int max() and min() are calls into PoCL's kernel library as well */
#define IMAX(a, b) ((a) > (b) ? (a) : (b))
#define IMIN(a, b) ((a) < (b) ? (a) : (b))

#if PERIODIC_X
#define NB_X(x) ((x) + nbsx_)
#define X_SEGMENTS_ 2
#else
#define NB_X(x) (x)
#define X_SEGMENTS_ 1
#endif
#if PERIODIC_Y && DIM == 3
#define NB_Y(y) ((y) + nbsy_)
#else
#define NB_Y(y) (y)
#endif
#if DIM == 2
#define NB_POS(p) ((vec)(NB_X((p).x), (p).y))
#else
#define NB_POS(p) ((vec)(NB_X((p).x), NB_Y((p).y), (p).z, (real)0))
#endif

/* The cells [x0_, x1_] of segment s_ of a row around column cx_, and the shift nbsx_ of its
 * neighbours: s_ = 0 the cells within the grid, s_ = 1 (periodic x only) those past an end,
 * taken from the other end. Empty (x0_ > x1_) where there are none. */
#if PERIODIC_X
#define ROW_SEGMENT_                                                                       \
  int x0_ = IMAX(cx_ - NB, 0), x1_ = IMIN(cx_ + NB, NCX - 1);                              \
  real nbsx_ = (real)0;                                                                    \
  if (s_ == 1) {                                                                           \
    if (cx_ - NB < 0) {                                                                    \
      x0_ = cx_ - NB + NCX;                                                                \
      x1_ = NCX - 1;                                                                       \
      nbsx_ = -(PERIOD_X);                                                                 \
    } else if (cx_ + NB > NCX - 1) {                                                       \
      x0_ = 0;                                                                             \
      x1_ = cx_ + NB - NCX;                                                                \
      nbsx_ = PERIOD_X;                                                                    \
    } else {                                                                               \
      x1_ = -1;                                                                            \
    }                                                                                      \
  }
#else
#define ROW_SEGMENT_                                                                       \
  const int x0_ = IMAX(cx_ - NB, 0), x1_ = IMIN(cx_ + NB, NCX - 1);
#endif

/* The neighbour scan shared by every kernel that sums over neighbours: for the cell c of a
 * particle, the contiguous index ranges [jb, je) of the sorted particles in the cells around
 * it (one per row of cells, and per segment of a row that wraps: 2 NB + 1 rows in 2D,
 * (2 NB + 1)^2 in 3D). Needs `begin`. */
#if DIM == 2
#define FOR_NEIGHBOUR_RANGES(c, jb, je)                                                    \
  {                                                                                        \
    const int cx_ = (int)((c) % NCX), cz_ = (int)((c) / NCX);                              \
    const int z1_ = IMIN(cz_ + NB, NCZ - 1);                                               \
    for (int z_ = IMAX(cz_ - NB, 0); z_ <= z1_; z_++)                                      \
      for (int s_ = 0; s_ < X_SEGMENTS_; s_++) {                                           \
        ROW_SEGMENT_                                                                       \
        if (x0_ > x1_) continue;                                                           \
        const uint row_ = (uint)NCX * (uint)z_;                                            \
        const uint jb = begin[row_ + x0_], je = begin[row_ + x1_ + 1];
#define END_NEIGHBOUR_RANGES \
  }                          \
  }
#else
#if PERIODIC_Y
#define Y_RANGE_(cy_) for (int yy_ = cy_ - NB; yy_ <= cy_ + NB; yy_++)
#define Y_ROW_                                                                             \
  const int y_ = yy_ < 0 ? yy_ + NCY : (yy_ >= NCY ? yy_ - NCY : yy_);                     \
  const real nbsy_ = yy_ < 0 ? -(PERIOD_Y) : (yy_ >= NCY ? (PERIOD_Y) : (real)0);
#else
#define Y_RANGE_(cy_) for (int yy_ = IMAX(cy_ - NB, 0); yy_ <= IMIN(cy_ + NB, NCY - 1); yy_++)
#define Y_ROW_ const int y_ = yy_;
#endif
#define FOR_NEIGHBOUR_RANGES(c, jb, je)                                                    \
  {                                                                                        \
    const int cx_ = (int)((c) % NCX), cy_ = (int)(((c) / NCX) % NCY);                      \
    const int cz_ = (int)((c) / (NCX * NCY));                                              \
    const int z1_ = IMIN(cz_ + NB, NCZ - 1);                                               \
    for (int z_ = IMAX(cz_ - NB, 0); z_ <= z1_; z_++)                                      \
      Y_RANGE_(cy_)                                                                        \
      for (int s_ = 0; s_ < X_SEGMENTS_; s_++) {                                           \
        Y_ROW_                                                                             \
        ROW_SEGMENT_                                                                       \
        if (x0_ > x1_) continue;                                                           \
        const uint row_ = (uint)NCX * ((uint)y_ + (uint)NCY * (uint)z_);                   \
        const uint jb = begin[row_ + x0_], je = begin[row_ + x1_ + 1];
#define END_NEIGHBOUR_RANGES \
  }                          \
  }
#endif

__kernel void cell_index(const uint n, __global const vec *pos, __global uint *code,
                         __global uint *cell, __global uint *count,
                         __global uint *counters) {
  const uint i = get_global_id(0);
  if (i >= n) return;
  uint c = code[i];
  /* a slot without a particle goes to the very last cell, the free slots a zone fills */
  uint cid = (c & OUT_GONE) ? NCELLS + 1u : NCELLS;
  if (!(c & OUT_MASK)) {
    const uint k = cell_of(pos[i]);
    if (k < NCELLS) {
      cid = k;
    } else {
      code[i] = c | OUT_POS;
      atomic_inc(&counters[C_OUTPOS]);
    }
  }
  cell[i] = cid;
  atomic_inc(&count[cid]);
}

/* Exclusive scan of count[0..NCELLS+1] into begin[0..NCELLS+2] over nblocks
 * contiguous blocks of cells, one work-item each: scan_sums adds up each block, scan_write
 * adds the sums before its block and scans the block from there. A single work-group with
 * barriers ran on one CPU core: 0.50 ms a step for the bench's 73,000 cells, 0.12 ms now. */
/* The cells [k0, k1) of block b; false for a work-item past the last block. */
inline bool scan_block(const uint b, const uint nblocks, uint *k0, uint *k1) {
  const uint total = NCELLS + 2u;
  const uint chunk = (total + nblocks - 1) / nblocks;
  *k0 = min(b * chunk, total);
  *k1 = min(*k0 + chunk, total);
  return b < nblocks;
}

__kernel void scan_sums(const uint nblocks, __global const uint *count,
                        __global uint *block_sum) {
  const uint b = get_global_id(0);
  uint k0, k1;
  if (!scan_block(b, nblocks, &k0, &k1)) return;
  uint s = 0;
  for (uint k = k0; k < k1; k++) s += count[k];
  block_sum[b] = s;
}

__kernel void scan_write(const uint nblocks, __global const uint *count,
                         __global const uint *block_sum, __global uint *begin,
                         __global uint *counters) {
  const uint b = get_global_id(0);
  uint k0, k1;
  if (!scan_block(b, nblocks, &k0, &k1)) return;
  uint acc = 0;
  for (uint k = 0; k < b; k++) acc += block_sum[k];
  for (uint k = k0; k < k1; k++) { begin[k] = acc; acc += count[k]; }
  if (k0 < k1 && k1 == NCELLS + 2u) {
    begin[NCELLS + 2u] = acc;
    counters[C_NACTIVE] = begin[NCELLS];
  }
}

/* Each particle takes a slot of its cell's slice by counting the cell's count down: the
 * order inside a cell is sort_cells' to fix, and the counts end at zero, ready for the next
 * cell_index (no clearing pass, no cursor table). */
__kernel void scatter_cells(const uint n, __global const uint *cell,
                            __global const uint *begin, __global uint *count,
                            __global uint *perm) {
  const uint i = get_global_id(0);
  if (i >= n) return;
  const uint c = cell[i];
  perm[begin[c] + atomic_dec(&count[c]) - 1u] = i;
}

/* Insertion sort of each cell's slice of perm by particle id, by the work-item of the slice's
 * first index (one work-item per particle: a grid has more cells than particles, most of
 * them empty). Another work-item of the slice may read perm while it is sorted, but any
 * value it reads belongs to the same cell, so it returns as it should. */
__kernel void sort_cells(const uint n, __global const uint *begin, __global const uint *cell,
                         __global const uint *id, __global uint *perm,
                         __global uint *sorted_cell) {
  const uint k0 = get_global_id(0);
  if (k0 >= n) return;
  const uint c = cell[perm[k0]];
  if (c > NCELLS) { /* free slots: their order does not matter (inout.cl overwrites them) */
    sorted_cell[k0] = c;
    return;
  }
  const uint b = begin[c];
  if (k0 != b) return;
  const uint e = begin[c + 1];
  for (uint k = b + 1; k < e; k++) {
    const uint p = perm[k], key = id[p];
    uint m = k;
    while (m > b && id[perm[m - 1]] > key) { perm[m] = perm[m - 1]; m--; }
    perm[m] = p;
  }
  for (uint k = b; k < e; k++) sorted_cell[k] = c;
}

/* Reorder every per-particle array that carries state across steps, and refresh pressure. */
__kernel void gather(const uint n, __global const uint *perm,
                     __global const vec *pos, __global vec *pos_out,
                     __global const vec *vel, __global vec *vel_out,
                     __global const real *rho, __global real *rho_out,
                     __global const uint *code, __global uint *code_out,
                     __global const uint *id, __global uint *id_out,
#if INTEGRATOR_VERLET
                     __global const vec *velm1, __global vec *velm1_out,
                     __global const real *rhom1, __global real *rhom1_out,
#endif
#if VISCO_SPS
                     __global const real *tau, __global real *tau_out,
#endif
                     __global real *press) {
  const uint i = get_global_id(0);
  if (i >= n) return;
  const uint j = perm[i];
  pos_out[i] = pos[j];
  vel_out[i] = vel[j];
  const real r = rho[j];
  rho_out[i] = r;
  code_out[i] = code[j];
  id_out[i] = id[j];
#if INTEGRATOR_VERLET
  velm1_out[i] = velm1[j];
  rhom1_out[i] = rhom1[j];
#endif
#if VISCO_SPS /* component-major: component k of particle i at k N_PARTICLES + i */
  for (uint k = 0; k < TAU_N; k++) tau_out[k * N_PARTICLES + i] = tau[k * N_PARTICLES + j];
#endif
  press[i] = eos_pressure(r);
}
