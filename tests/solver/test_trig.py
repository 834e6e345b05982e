"""kinfk's own cos and sin (kinfk/solver/_kernel_trig.h in the compiled kernel, kinfk/solver/trig.py
in the NumPy one): within 1 ulp of libm's (``math.cos``, ``math.sin``: correctly rounded in
practice) at seeded angles and edge cases, the same bits in C and NumPy, and the kernels' poses
and Jacobians the same bits with them (scripts/trig_error.py measures the bound against mpmath).
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import kinfk
from kinfk.solver import trig

from conftest import KERNELS, REPO, SEED, erd_share

needs_compiled = pytest.mark.skipif("compiled" not in KERNELS, reason="installed without the compiled kernel")
HALF_PI = math.pi / 2
EDGES = [0.0, -0.0, 5e-324, -5e-324, 1e-300, 2.0**-27, -(2.0**-27), math.nextafter(2.0**-27, 0.0), 1e-8, HALF_PI, math.pi,
         -math.pi, 2 * math.pi, 0.7853981633974483, 100.0, 1e4, 2.0**19, -(2.0**19), math.nextafter(2.0**19, math.inf),
         1e6, 1e22, -1.7976931348623157e308]  # fmt: skip


def angles() -> np.ndarray:
    """Seeded angles: uniform in [-pi, pi] and [-1e4, 1e4], beyond the reduction's range, tiny,
    the doubles nearest k pi / 2 and their neighbours (where the reduction cancels most), EDGES."""
    rng = np.random.default_rng(SEED)
    near = np.arange(-20_000, 20_001) * HALF_PI
    return np.concatenate([
        rng.uniform(-np.pi, np.pi, 50_000),
        rng.uniform(-1e4, 1e4, 50_000),
        rng.uniform(-1e7, 1e7, 2_000),
        rng.uniform(-1e-6, 1e-6, 2_000) * 10.0 ** rng.integers(-300, 0, 2_000),
        near, np.nextafter(near, np.inf), np.nextafter(near, -np.inf),
        EDGES,
    ])  # fmt: skip


def ulps(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """|a - b| in units in the last place: how many doubles lie between them (0 for equal, +0 vs -0 1)."""
    ia, ib = a.view(np.int64), b.view(np.int64)
    ia = np.where(ia < 0, np.int64(-(2**63)) - ia, ia)  # the doubles in order, as integers
    ib = np.where(ib < 0, np.int64(-(2**63)) - ib, ib)
    return np.abs(ia - ib)


def libm(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.array([math.cos(v) for v in x]), np.array([math.sin(v) for v in x])


def test_cos_and_sin_are_within_one_ulp_of_libm() -> None:
    x = angles()
    cos, sin = trig.cos_sin(x)
    libm_cos, libm_sin = libm(x)
    assert ulps(cos, libm_cos).max() <= 1 and ulps(sin, libm_sin).max() <= 1
    assert np.count_nonzero(ulps(sin, libm_sin)) > 0  # not libm's (which the bound would allow)
    beyond = np.abs(x) > trig.LIMIT
    assert beyond.sum() > 1000 and np.array_equal(cos[beyond], libm_cos[beyond])  # libm's there


def test_the_edges_are_libm_s_to_the_sign_and_nan_for_nan_and_infinities() -> None:
    x = np.array([0.0, -0.0, 5e-324, -5e-324, 2.0**-28, -(2.0**-28)])
    cos, sin = trig.cos_sin(x)
    assert sin.tobytes() == x.tobytes()  # sin x = x, -0 included
    assert np.array_equal(cos, np.ones(6))
    cos, sin = trig.cos_sin(np.array([np.inf, -np.inf, np.nan]))
    assert np.isnan(cos).all() and np.isnan(sin).all()
    cos, sin = trig.cos_sin(np.array([HALF_PI, math.pi]))
    assert (cos[0], sin[0], cos[1], sin[1]) == (math.cos(HALF_PI), math.sin(HALF_PI), math.cos(math.pi), math.sin(math.pi))


def test_cos_and_sin_keep_the_shape() -> None:
    x = np.linspace(-4.0, 4.0, 24).reshape(2, 3, 4)
    cos, sin = trig.cos_sin(x)
    assert cos.shape == sin.shape == (2, 3, 4)
    assert np.array_equal(cos.ravel(), trig.cos_sin(x.ravel())[0])


def test_trig_py_has_the_header_s_constants() -> None:
    """The NumPy version computes with the C header's constants, name for name."""
    text = (REPO / "kinfk" / "solver" / "_kernel_trig.h").read_text()
    constants = dict(re.findall(r"^#define KINFK_TRIG_([A-Z0-9_]+) (-?0x[0-9a-f.]+p[-+]?\d+)", text, re.MULTILINE))
    assert len(constants) == 20
    assert {name: float.fromhex(value) for name, value in constants.items()} == {name: getattr(trig, name) for name in constants}


@needs_compiled
def test_the_compiled_cos_and_sin_are_the_numpy_ones_bit_for_bit() -> None:
    from kinfk.solver import _kernel

    x = np.concatenate([angles(), [np.nan, np.inf, -np.inf]])
    for n in (len(x), 1, 2, 3, 5):  # every tail of a 4-lane block
        cos, sin = np.empty(n), np.empty(n)
        _kernel.cos_sin(x[:n], cos, sin)
        assert _kernel.TRIG in ("kinfk", "libm")
        if _kernel.TRIG == "libm":
            assert np.array_equal(cos, libm(x[:n])[0], equal_nan=True)
            continue
        expected_cos, expected_sin = trig.cos_sin(x[:n])
        assert cos.tobytes() == expected_cos.tobytes() and sin.tobytes() == expected_sin.tobytes()


@needs_compiled
@pytest.mark.parametrize("robot", ["panda_description/urdf/panda.urdf", "talos_data/robots/talos_reduced.urdf"])
def test_the_kernels_poses_and_jacobians_are_the_same_bits(robot: str) -> None:
    from kinfk.solver import _kernel

    if _kernel.TRIG != "kinfk":
        pytest.skip("the compiled kernel was built on libm's sin and cos (KINFK_TRIG=libm)")
    path = erd_share() / "example-robot-data" / "robots" / robot
    compiled, numpy = kinfk.load(path, kernel="compiled"), kinfk.load(path, kernel="numpy")
    lower, upper = compiled.limits
    Q = np.random.default_rng(SEED).uniform(np.maximum(lower, -7.0), np.minimum(upper, 7.0), (37, compiled.dof))
    tip = compiled.link_names[-1]
    assert compiled.fk(Q).array.tobytes() == numpy.fk(Q).array.tobytes()
    assert compiled.fk(Q[5]).array.tobytes() == numpy.fk(Q[5]).array.tobytes()
    assert compiled.jacobian(tip, Q).tobytes() == numpy.jacobian(tip, Q).tobytes()
    assert compiled.jacobian(tip, Q[5]).tobytes() == numpy.jacobian(tip, Q[5]).tobytes()
