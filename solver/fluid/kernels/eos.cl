/* Build defines: B_EOS, GAMMA_INT, GAMMA_REAL, INV_RHO0.
 * Uses: common.cl. */
/* Fluid equation of state (fluid scenes only). */

/* Tait equation of state. */
inline real eos_pressure(real rho) {
#ifdef GAMMA_INT
  /* A constant-count product: pown() is a library call on PoCL and costs ~20x more. */
  const real x = rho * INV_RHO0;
  real y = x;
  for (int k = 1; k < GAMMA_INT; k++) y *= x;
  return B_EOS * (y - (real)1);
#else
  return B_EOS * (pow(rho * INV_RHO0, GAMMA_REAL) - (real)1);
#endif
}
