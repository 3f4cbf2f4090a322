/* The practical ceiling for one fluid interaction pass on this CPU: the same pairs, the same
 * arithmetic as solver/fluid/kernels/fluid.cl's interact_fluid (2D, Wendland, artificial viscosity,
 * Fourtakas density diffusion: the dam-break bench configuration), as a plain C loop over
 * the sorted particles and their contiguous cell ranges, OpenMP over particles. Built by
 * solver/bench_ceiling.py with gcc -O3 -march=native -fopenmp and the very build defines the
 * OpenCL kernel gets, so both compute the same numbers (the driver checks that they do).
 *
 * usage: interaction_ceiling DIR REPEATS   (DIR holds the dumped arrays; writes DIR/c_ace.bin
 * and DIR/c_drho.bin, prints {"best_ms": ...}) */
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#if USE_DOUBLE
typedef double real;
#define SQRT sqrt
#else
typedef float real;
#define SQRT sqrtf
#endif
typedef unsigned int uint;
typedef struct { real x, z; } vec2;

/* TYPE_MASK and T_FLUID come with the program's build defines (solver/device_layout.py) */
#define fmax_(a, b) ((a) > (b) ? (a) : (b))
#define imax(a, b) ((a) > (b) ? (a) : (b))
#define imin(a, b) ((a) < (b) ? (a) : (b))

static void *load(const char *dir, const char *name, size_t *bytes) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s.bin", dir, name);
  FILE *f = fopen(path, "rb");
  if (!f) { perror(path); exit(1); }
  fseek(f, 0, SEEK_END);
  *bytes = (size_t)ftell(f);
  fseek(f, 0, SEEK_SET);
  void *p = malloc(*bytes);
  if (fread(p, 1, *bytes, f) != *bytes) { perror(path); exit(1); }
  fclose(f);
  return p;
}

static void save(const char *dir, const char *name, const void *p, size_t bytes) {
  char path[4096];
  snprintf(path, sizeof path, "%s/%s.bin", dir, name);
  FILE *f = fopen(path, "wb");
  fwrite(p, 1, bytes, f);
  fclose(f);
}

static inline real kernel_fk(real rr2) {
  const real q = SQRT(rr2) * INV_H;
  const real w = (real)1 - (real)0.5 * q;
  return KERNEL_FK0 * w * w * w;
}

static void pass(uint n, const vec2 *pos, const vec2 *vel, const real *rho, const real *press,
                 const uint *code, const uint *pcell, const uint *begin, vec2 *ace,
                 real *drho, real *dtlim) {
#pragma omp parallel for schedule(static)
  for (uint i = 0; i < n; i++) {
    const vec2 pa = pos[i], va = vel[i];
    const real rhoa = rho[i], pra = press[i], inv_rhoa = (real)1 / rhoa;
    const int fa = (code[i] & TYPE_MASK) == T_FLUID;
    const uint c = pcell[i];
    real ax = 0, az = 0, arc = 0, ddt = 0, visc = 0;
    const int cx = (int)(c % NCX), cz = (int)(c / NCX);
    const int x0 = imax(cx - NB, 0), x1 = imin(cx + NB, NCX - 1);
    for (int zr = imax(cz - NB, 0); zr <= imin(cz + NB, NCZ - 1); zr++) {
      const uint row = (uint)NCX * (uint)zr;
      const uint jb = begin[row + x0], je = begin[row + x1 + 1];
      for (uint j = jb; j < je; j++) {
        const real dx = pa.x - pos[j].x, dz = pa.z - pos[j].z;
        const real rr2 = dx * dx + dz * dz;
        if (rr2 >= SUPPORT2 || rr2 < MIN_RR2) continue;
        const int fb = (code[j] & TYPE_MASK) == T_FLUID;
        if (!fa && !fb) continue;
        const real fk = kernel_fk(rr2);
        const real gx = fk * dx, gz = fk * dz;
        const real dvx = va.x - vel[j].x, dvz = va.z - vel[j].z;
        const real rhob = rho[j], inv_rhob = (real)1 / rhob;
        const real volb = MASS_F * inv_rhob;
        const real inv_r2e = (real)1 / (rr2 + ETA2);
        arc += volb * (dvx * gx + dvz * gz);
        const real dvdx = dvx * dx + dvz * dz;
        const real dot_rr2 = dvdx * inv_r2e;
        visc = fmax_(visc, fabs(dot_rr2));
        if (fa) {
          real pi = (pra + press[j]) * inv_rhoa * inv_rhob;
          if (dvdx < (real)0) pi -= VISC_ALPHA * C0 * H * dot_rr2 * (real)2 / (rhoa + rhob);
          ax -= (MASS_F * pi) * gx;
          az -= (MASS_F * pi) * gz;
          if (fb) {
            const real gzab = -(GRAV_X * dx + GRAV_Z * dz);
            const real x = RHO0 * gzab * INV_B_EOS;
            const real rhoh = RHO0 * INV_GAMMA * x * ((real)1 + (real)0.5 * (INV_GAMMA - (real)1) * x);
            ddt += ((rhob - rhoa) - rhoh) * (dx * gx + dz * gz) * inv_r2e * volb;
          }
        }
      }
    }
    drho[i] = rhoa * arc + DDT_COEF * ddt;
    const real dtcv = H / (C0 + H * visc);
    if (fa) {
      const real gx_ = ax + GRAV_X, gz_ = az + GRAV_Z;
      ace[i].x = gx_;
      ace[i].z = gz_;
      const real amag = SQRT(gx_ * gx_ + gz_ * gz_);
      dtlim[i] = fmin(SQRT(H / fmax_(amag, (real)1e-30)), dtcv);
    } else {
      ace[i].x = 0;
      ace[i].z = 0;
      dtlim[i] = dtcv;
    }
  }
}

int main(int argc, char **argv) {
  if (argc < 3) { fprintf(stderr, "usage: %s DIR REPEATS\n", argv[0]); return 2; }
  const char *dir = argv[1];
  const int reps = atoi(argv[2]);
  size_t b;
  const vec2 *pos = load(dir, "pos", &b);
  const uint n = (uint)(b / sizeof(vec2));
  const vec2 *vel = load(dir, "vel", &b);
  const real *rho = load(dir, "rho", &b);
  const real *press = load(dir, "press", &b);
  const uint *code = load(dir, "code", &b);
  const uint *pcell = load(dir, "pcell", &b);
  const uint *begin = load(dir, "begin", &b);
  vec2 *ace = malloc(n * sizeof(vec2));
  real *drho = malloc(n * sizeof(real)), *dtlim = malloc(n * sizeof(real));
  pass(n, pos, vel, rho, press, code, pcell, begin, ace, drho, dtlim);
  save(dir, "c_ace", ace, n * sizeof(vec2));
  save(dir, "c_drho", drho, n * sizeof(real));
  double best = 1e30;
  for (int r = 0; r < reps; r++) {
    const double t0 = omp_get_wtime();
    pass(n, pos, vel, rho, press, code, pcell, begin, ace, drho, dtlim);
    const double t = omp_get_wtime() - t0;
    if (t < best) best = t;
  }
  printf("{\"best_ms\": %.4f, \"particles\": %u, \"threads\": %d}\n", best * 1e3, n,
         omp_get_max_threads());
  return 0;
}
