"""How accurate are kinfk's own cos and sin (kinfk/solver/_kernel_trig.h, kinfk/solver/trig.py)?

Measured once, by this script (not a test: minutes of work): N angles (default 10^8), a quarter
each uniform in [-pi, pi], uniform in [-1e4, 1e4], near multiples of pi/2 (the double nearest
k pi/2, 1 <= |k| <= 6366, moved by up to 2^20 ulps either way: where the reduction cancels most), and
tiny (10^u, u uniform in [-300, -3], either sign); seeded, in chunks of 10^6.

- every angle: the compiled kernel's values (where built on its own sin and cos) and the NumPy
  version's, which must be the same bits, against libm's (NumPy's np.cos and np.sin, checked to
  be libm's, math.cos and math.sin, on the subsample below): max difference in ulps, and how many
  values differ;
- a subsample (default 10^6, every 100th angle): against mpmath at 160 bits, the error in ulps of
  the exact value (max, and libm's own on the same angles, for scale).

``--coefficients`` instead re-derives the polynomials' coefficients: Remez's algorithm in mpmath
for sin r / r - 1 = z S(z) and cos r - 1 + z/2 = z^2 C(z), z = r^2 <= 0.7855^2, relative
errors weighted, S's and C's first coefficients fixed at -1/6 and 1/24 rounded to double.

    python scripts/trig_error.py                 # about 10 minutes on one core
    python scripts/trig_error.py --n 1e6 --sample 1e4
    python scripts/trig_error.py --coefficients
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

import mpmath as mp
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from kinfk.solver import trig

SEED = 20261213
CHUNK = 1_000_000
HALF_PI = math.pi / 2


def chunk_angles(rng: np.random.Generator, n: int) -> np.ndarray:
    """n angles, a quarter of each spread (see the module)."""
    q = n // 4
    k = rng.integers(1, 6367, n - 3 * q) * rng.choice([-1, 1], n - 3 * q)  # not 0: 2^20 ulps below 0's bits are NaNs
    near = (k * HALF_PI).view(np.int64) + rng.integers(-(2**20), 2**20 + 1, n - 3 * q)
    tiny = 10.0 ** rng.uniform(-300, -3, q) * rng.choice([-1.0, 1.0], q)
    return np.concatenate([rng.uniform(-np.pi, np.pi, q), rng.uniform(-1e4, 1e4, q), near.view(np.float64), tiny])


def ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """How many doubles lie between a and b."""
    ia, ib = a.view(np.int64), b.view(np.int64)
    ia = np.where(ia < 0, np.int64(-(2**63)) - ia, ia)
    ib = np.where(ib < 0, np.int64(-(2**63)) - ib, ib)
    return np.abs(ia - ib)


def exact_error(value: float, exact: mp.mpf) -> float:
    """|value - exact| in ulps of exact (the spacing of doubles at exact's binade)."""
    if exact == 0:
        return 0.0 if value == 0 else math.inf
    _, e = mp.frexp(exact)  # exact = m 2^e, 1/2 <= |m| < 1: its doubles are 2^(e - 53) apart
    return float(abs(mp.mpf(value) - exact) / mp.ldexp(1, int(e) - 53))


def compiled_cos_sin() -> tuple[str, object]:
    """The compiled kernel's cos_sin where it was built on kinfk's sin and cos, else why not."""
    try:
        from kinfk.solver import _kernel
    except ModuleNotFoundError:
        return "not built", None
    if _kernel.TRIG != "kinfk":
        return f"built on {_kernel.TRIG}'s sin and cos", None
    return "compiled kernel", _kernel.cos_sin


def measure(n: int, sample_every: int) -> None:
    rng = np.random.default_rng(SEED)
    compiled_name, compiled = compiled_cos_sin()
    print(f"{n:,} angles in chunks of {CHUNK:,}; compiled kernel: {compiled_name}; mpmath every {sample_every}th angle")
    worst = {"cos": 0, "sin": 0}
    worst_at = {"cos": 0.0, "sin": 0.0}
    differ = {"cos": 0, "sin": 0}
    not_same = 0
    sample: list[float] = []
    start = time.perf_counter()
    for done in range(0, n, CHUNK):
        x = chunk_angles(rng, min(CHUNK, n - done))
        cos, sin = trig.cos_sin(x)
        if compiled is not None:
            c, s = np.empty_like(x), np.empty_like(x)
            compiled(x, c, s)  # type: ignore[operator]
            not_same += int(np.count_nonzero((c.view(np.int64) != cos.view(np.int64)) | (s.view(np.int64) != sin.view(np.int64))))
        for name, mine, theirs in (("cos", cos, np.cos(x)), ("sin", sin, np.sin(x))):
            d = ulps(mine, theirs)
            differ[name] += int(np.count_nonzero(d))
            if d.max() > worst[name]:
                worst[name], worst_at[name] = int(d.max()), float(x[np.argmax(d)])
        sample.extend(x[::sample_every].tolist())
    elapsed = time.perf_counter() - start
    print(f"against libm (np.cos, np.sin), all {n:,} angles ({elapsed:.0f} s):")
    for name in ("cos", "sin"):
        print(
            f"  {name}: max {worst[name]} ulp (at {worst_at[name]!r}), {differ[name]:,} values differ ({100 * differ[name] / n:.2f} %)"
        )
    if compiled is not None:
        print(f"  compiled kernel vs NumPy version: {not_same:,} angles not the same bits")

    mp.mp.prec = 160
    xs = np.array(sample)
    cos, sin = trig.cos_sin(xs)
    np_libm = (np.cos(xs), np.sin(xs))
    math_libm = (np.array([math.cos(v) for v in sample]), np.array([math.sin(v) for v in sample]))
    same_libm = all(np.array_equal(a, b, equal_nan=True) for a, b in zip(np_libm, math_libm, strict=True))
    print(
        f"against mpmath ({mp.mp.prec} bits), {len(sample):,} angles; np.cos and np.sin equal math.cos and math.sin there: {same_libm}"
    )
    start = time.perf_counter()
    errors = {"cos": [0.0, 0.0, 0.0], "sin": [0.0, 0.0, 0.0]}  # kinfk max, its angle, libm max
    for i, v in enumerate(sample):
        exact_x = mp.mpf(v)
        for name, exact, mine, theirs in (
            ("cos", mp.cos(exact_x), cos[i], math_libm[0][i]),
            ("sin", mp.sin(exact_x), sin[i], math_libm[1][i]),
        ):
            e = exact_error(float(mine), exact)
            if e > errors[name][0]:
                errors[name][0], errors[name][1] = e, v
            errors[name][2] = max(errors[name][2], exact_error(float(theirs), exact))
    print(f"  ({time.perf_counter() - start:.0f} s)")
    for name in ("cos", "sin"):
        mine_max, at, libm_max = errors[name]
        print(f"  {name}: max error {mine_max:.3f} ulp (at {at!r}); libm's {libm_max:.3f} ulp")


# --- the coefficients ---------------------------------------------------------------------------
R_MAX = mp.mpf("0.7855")  # pi/4 and the rounding of n


def remez(f, degree: int, a: mp.mpf, b: mp.mpf, weight, iterations: int = 30) -> tuple[list[mp.mpf], mp.mpf]:  # type: ignore[no-untyped-def]
    """The polynomial (coefficients, lowest first) of ``degree`` minimising max |weight (p - f)| on [a, b], and that max."""
    n = degree + 2
    ref = [(a + b) / 2 - (b - a) / 2 * mp.cos(mp.pi * i / (n - 1)) for i in range(n)]
    coefficients, level = [mp.mpf(0)] * (degree + 1), mp.mpf(0)
    for _ in range(iterations):
        A, y = mp.matrix(n, n), mp.matrix(n, 1)
        for i, z in enumerate(ref):
            for j in range(degree + 1):
                A[i, j] = z**j
            A[i, degree + 1] = (-1) ** i / weight(z)
            y[i] = f(z)
        solution = mp.lu_solve(A, y)
        coefficients, level = [solution[j] for j in range(degree + 1)], solution[degree + 1]

        def error(z: mp.mpf, c: list[mp.mpf] = coefficients) -> mp.mpf:
            return weight(z) * (mp.polyval(c[::-1], z) - f(z))

        grid = [a + (b - a) * i / 4000 for i in range(4001)]
        values = [error(z) for z in grid]
        points = [grid[0]]
        for i in range(1, len(grid) - 1):
            if (values[i] - values[i - 1]) * (values[i + 1] - values[i]) <= 0:  # a local extremum: refined
                lo, hi, sign = grid[i - 1], grid[i + 1], mp.sign(values[i])
                for _ in range(60):
                    m1, m2 = lo + (hi - lo) * mp.mpf("0.382"), lo + (hi - lo) * mp.mpf("0.618")
                    lo, hi = (lo, m2) if -sign * error(m1) < -sign * error(m2) else (m1, hi)
                points.append((lo + hi) / 2)
        points.append(grid[-1])
        alternating: list[tuple[mp.mpf, mp.mpf]] = []
        for z in points:
            e = error(z)
            if alternating and mp.sign(alternating[-1][1]) == mp.sign(e):
                if abs(e) > abs(alternating[-1][1]):
                    alternating[-1] = (z, e)
            else:
                alternating.append((z, e))
        while len(alternating) > n:
            alternating.pop(0 if abs(alternating[0][1]) < abs(alternating[-1][1]) else -1)
        ref = [z for z, _ in alternating]
        if abs(max(abs(e) for _, e in alternating) - abs(level)) < abs(level) * mp.mpf("1e-12"):
            break
    return coefficients, abs(level)


def coefficients() -> None:
    mp.mp.dps = 60

    def sin_part(z: mp.mpf) -> mp.mpf:  # (sin r - r) / r^3
        r = mp.sqrt(z)
        return (mp.sin(r) - r) / (z * r)

    def cos_part(z: mp.mpf) -> mp.mpf:  # (cos r - 1 + r^2 / 2) / r^4
        return (mp.cos(mp.sqrt(z)) - 1 + z / 2) / (z * z)

    b = R_MAX**2
    a = b * mp.mpf("1e-9")
    for name, f, first, power in (("S", sin_part, float(mp.mpf(-1) / 6), 2), ("C", cos_part, float(mp.mpf(1) / 24), 3)):
        # p = first + z q(z): q fitted to (f - first) / z, the error weighted by z^power (relative to the result)
        q, level = remez(lambda z, f=f, first=first: (f(z) - first) / z, 4, a, b, lambda z, p=power: z**p)
        values = [first] + [float(c) for c in q]
        print(f"{name}: weighted error 2^{float(mp.log(level, 2)):.1f}")
        for i, v in enumerate(values, start=1):
            print(f"  KINFK_TRIG_{name}{i} {v.hex()}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=float, default=1e8, help="angles (default 1e8)")
    parser.add_argument("--sample", type=float, default=1e6, help="of which checked against mpmath (default 1e6)")
    parser.add_argument("--coefficients", action="store_true", help="re-derive the polynomials' coefficients instead")
    args = parser.parse_args(argv)
    if args.coefficients:
        coefficients()
        return 0
    n = int(args.n)
    measure(n, max(1, n // int(args.sample)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
