"""cos and sin within 1 ulp, in NumPy: kinfk/solver/_kernel_trig.h's computation, operation for operation.

The compiled kernel computes its joints' cos and sin with _kernel_trig.h (4 lanes at a time); the
NumPy kernel with :func:`cos_sin`, the same additions and multiplications of float64 values in
the same order (NumPy rounds each once and fuses none), the same selections: the two give the
same bits, so the kernels' poses agree bit for bit. The header's comment gives the method
(Cody-Waite reduction with a 4-part pi/2, degree-5 minimax polynomials); beyond LIMIT,
``math.cos`` and ``math.sin`` (libm's, as the header calls), value by value; NaN for NaN and
infinities, as libm. scripts/trig_error.py measures the error bound.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from numpy.typing import NDArray

    from ..typing import Array

# The constants of _kernel_trig.h, by the same names (tests/solver/test_trig.py compares them).
TO_QUARTERS = float.fromhex("0x1.45f306dc9c883p-1")  # 2/pi
SHIFTER = float.fromhex("0x1.8p52")
P1 = float.fromhex("0x1.921fb54400000p+0")
P2 = float.fromhex("0x1.0b4611a600000p-34")
P3 = float.fromhex("0x1.3198a2e000000p-69")
P4 = float.fromhex("0x1.b839a252049c1p-104")
TINY = float.fromhex("0x1p-27")
LIMIT = float.fromhex("0x1p19")
S1, S2, S3, S4, S5, S6 = map(
    float.fromhex,
    ("-0x1.5555555555555p-3", "0x1.11111111106f2p-7", "-0x1.a01a019d8f74dp-13", "0x1.71de36946d5fdp-19",
     "-0x1.ae5f2b28e50c8p-26", "0x1.5dc6686ae64c0p-33"),
)  # fmt: skip
C1, C2, C3, C4, C5, C6 = map(
    float.fromhex,
    ("0x1.5555555555555p-5", "-0x1.6c16c16c16312p-10", "0x1.a01a019e394ccp-16", "-0x1.27e4f90aa445ap-22",
     "0x1.1eea8c60fc2dep-29", "-0x1.8ffbcd1c9b1c1p-37"),
)  # fmt: skip


BLOCK = 4096  # values a block: its dozen scratch arrays are allocated once a call, and stay in cache


def cos_sin(x: Array) -> tuple[Array, Array]:
    """cos x and sin x (new float64 arrays of x's shape) for angles ``x`` (radians), within 1 ulp,
    bit for bit as the compiled kernel's.

    Computed a block of BLOCK values at a time in a few scratch arrays (``out=``, each step the
    header's): a fresh temporary an operation would be memory faulted in anew, most of the time."""
    x = np.asarray(x, dtype=np.float64)
    flat = x.ravel()
    cos_x, sin_x = np.empty(flat.shape), np.empty(flat.shape)
    size = min(BLOCK, flat.size)
    floats, ints, masks = np.empty((7, size)), np.empty((2, size), dtype=np.int64), np.empty((2, size), dtype=bool)
    with np.errstate(all="ignore"):  # lanes beyond LIMIT compute garbage, then take libm's values
        for start in range(0, flat.size, BLOCK):
            m = min(BLOCK, flat.size - start)
            stop = start + m
            _block(flat[start:stop], cos_x[start:stop], sin_x[start:stop], floats[:, :m], ints[:, :m], masks[:, :m])
    return cos_x.reshape(x.shape), sin_x.reshape(x.shape)


def _block(x: Array, cos_x: Array, sin_x: Array, floats: Array, ints: NDArray[np.int64], masks: NDArray[np.bool_]) -> None:
    """cos_x, sin_x <- cos x, sin x (n,): the header's kinfk_cos_sin, operation for operation, in
    scratch arrays ``floats`` (7, n), ``ints`` (2, n) and ``masks`` (2, n)."""
    mul, add, sub = np.multiply, np.add, np.subtract
    t, r1, a, r2, b, e, f = floats
    quadrant, bits = ints
    mask = masks[0]
    mul(x, TO_QUARTERS, out=t)
    add(t, SHIFTER, out=t)
    np.bitwise_and(t.view(np.int64), 3, out=quadrant)
    n = sub(t, SHIFTER, out=t)
    # r = x - n (P1 + P2 + P3 + P4) = rh + rl
    mul(n, P1, out=r1)
    sub(x, r1, out=r1)  # r1 = x - n P1
    mul(n, P2, out=a)  # a2
    sub(r1, a, out=r2)
    sub(r2, r1, out=b)  # b2
    sub(r2, b, out=e)
    sub(r1, e, out=e)
    add(a, b, out=a)
    sub(e, a, out=e)  # e2 = (r1 - (r2 - b2)) - (a2 + b2)
    mul(n, P3, out=a)  # a3
    r3 = sub(r2, a, out=r1)
    sub(r3, r2, out=b)  # b3
    sub(r3, b, out=f)
    sub(r2, f, out=f)
    add(a, b, out=a)
    sub(f, a, out=f)  # e3 = (r2 - (r3 - b3)) - (a3 + b3)
    add(e, f, out=e)
    sub(e, mul(n, P4, out=a), out=e)  # low = (e2 + e3) - a4
    rh = add(r3, e, out=r2)
    sub(r3, rh, out=r3)
    rl = add(r3, e, out=r3)  # rl = (r3 - rh) + low
    z = mul(rh, rh, out=e)
    # sin r = rh + (v (S1 + z ps) + rl (1 - 0.5 z)), v = z rh, ps = S2 + z (S3 + z (S4 + z (S5 + z S6)))
    ps = mul(z, S6, out=a)
    for coefficient in (S5, S4, S3):
        add(ps, coefficient, out=ps)
        mul(z, ps, out=ps)
    add(ps, S2, out=ps)
    mul(z, ps, out=ps)
    add(ps, S1, out=ps)
    sin_r = mul(z, rh, out=b)
    mul(sin_r, ps, out=sin_r)
    hz = mul(z, 0.5, out=t)
    w = sub(1.0, hz, out=a)  # 1 - 0.5 z, also cos's w
    add(sin_r, mul(rl, w, out=f), out=sin_r)
    add(rh, sin_r, out=sin_r)
    # cos r = w + (((1 - w) - hz) + ((z z) pc - rh rl)), pc = C1 + z (C2 + z (C3 + z (C4 + z (C5 + z C6))))
    correction = sub(1.0, w, out=f)
    sub(correction, hz, out=correction)
    pc = mul(z, C6, out=t)
    for coefficient in (C5, C4, C3, C2):
        add(pc, coefficient, out=pc)
        mul(z, pc, out=pc)
    add(pc, C1, out=pc)
    mul(mul(z, z, out=z), pc, out=pc)
    sub(pc, mul(rh, rl, out=rh), out=pc)
    cos_r = add(w, add(correction, pc, out=correction), out=w)
    # by the quadrant: (sin, cos) = (s, c), (c, -s), (-s, -c), (-c, s); |x| < TINY: (x, 1)
    np.copyto(sin_x, sin_r)
    np.copyto(cos_x, cos_r)
    np.not_equal(np.bitwise_and(quadrant, 1, out=bits), 0, out=mask)
    np.copyto(sin_x, cos_r, where=mask)
    np.copyto(cos_x, sin_r, where=mask)
    np.not_equal(np.bitwise_and(quadrant, 2, out=bits), 0, out=mask)
    np.negative(sin_x, out=sin_x, where=mask)
    np.not_equal(np.bitwise_and(add(quadrant, 1, out=bits), 2, out=bits), 0, out=mask)
    np.negative(cos_x, out=cos_x, where=mask)
    magnitude = np.abs(x, out=e)
    np.less(magnitude, TINY, out=mask)
    np.copyto(sin_x, x, where=mask)
    np.copyto(cos_x, 1.0, where=mask)
    inside = np.less_equal(magnitude, LIMIT, out=masks[1])  # False beyond the reduction and for NaN
    if not inside.all():
        for i in np.nonzero(~inside)[0]:
            value = float(x[i])
            finite = math.isfinite(value)  # NaN for NaN and infinities, as libm (x - x)
            cos_x[i], sin_x[i] = (math.cos(value), math.sin(value)) if finite else (value - value, value - value)
