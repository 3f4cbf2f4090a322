"""The layouts the host and the kernels share, defined once here: a particle's code word
(type in the low bits, flags above), the slots of the state[] and counters[] buffers, and
the flags of counters[C_NAN]. The kernels receive them as build defines
(programs.build_spec), so a slot moved here moves in both and the two cannot disagree.
"""

from __future__ import annotations

# code[] (uint): type in bits 0-1; a moving boundary's motion index or a solid's body index
# from bit 8
TYPE_MASK = 3
T_FLUID, T_BOUND, T_MOVING, T_SOLID = 0, 1, 2, 3
OUT_POS, OUT_RHO, OUT_NAN = 4, 8, 16  # why a particle was excluded
OUT_MASK = OUT_POS | OUT_RHO | OUT_NAN
F_LOAD = 32  # a boundary particle whose fluid load a body_force probe sums
CODE_SHIFT = 8

# state[] (real): dt, time (Kahan-compensated), previous time, the limiting dt terms
S_DT, S_T, S_TC, S_TPREV, S_DTF, S_DTCV = 0, 1, 2, 3, 4, 5
S_LEN = 8

# counters[] (uint)
C_NACTIVE, C_STEP, C_NAN, C_OUTPOS, C_OUTRHO, C_DTMIN = 0, 1, 2, 3, 4, 5
C_LEN = 8

# counters[C_NAN] flags
NAN_STATE = 1  # a particle's state became NaN or infinite
NAN_INVERTED = 2  # a body particle's det F <= 0: its deformation folded over

_UNSIGNED = (
    "TYPE_MASK",
    "T_FLUID",
    "T_BOUND",
    "T_MOVING",
    "T_SOLID",
    "OUT_POS",
    "OUT_RHO",
    "OUT_NAN",
    "OUT_MASK",
    "F_LOAD",
    "NAN_STATE",
    "NAN_INVERTED",
)
_INDICES = (
    "CODE_SHIFT",
    "S_DT",
    "S_T",
    "S_TC",
    "S_TPREV",
    "S_DTF",
    "S_DTCV",
    "S_LEN",
    "C_NACTIVE",
    "C_STEP",
    "C_NAN",
    "C_OUTPOS",
    "C_OUTRHO",
    "C_DTMIN",
    "C_LEN",
)


def layout_defines() -> dict[str, str]:
    """The build defines of every program: flags as unsigned literals, slots as ints."""
    g = globals()
    return {**{k: f"{g[k]}u" for k in _UNSIGNED}, **{k: str(g[k]) for k in _INDICES}}
