"""Builds kinfk's one compiled piece, the forward-kinematics kernel (kinfk/solver/_kernel.pyx), with Cython,
where a C compiler works.

Everything else is in pyproject.toml. OpenMP threads the loop over configurations where the
compiler supports it (GCC on Linux); elsewhere the same loop runs on one core. Without a working
compiler (none installed, ``CC=false``, or a failed compile or link) the install goes on without
the extension, after a one-line warning: kinfk then runs the same recursion in NumPy
(kinfk/solver/numpy_kernel.py; ``kinfk --version`` says which). ``KINFK_REQUIRE_COMPILED=1`` makes that
failure an error instead, for builds that must ship the compiled kernel.
"""

import os
import sys

import numpy
from Cython.Build import cythonize
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext
from setuptools.errors import CCompilerError, ExecError, PlatformError

# What a missing or failing compiler raises: no compiler found for the platform (PlatformError),
# the command not found or failing (ExecError, and CompileError / LinkError, both CCompilerErrors).
BUILD_ERRORS = (CCompilerError, ExecError, PlatformError, OSError)


class OptionalBuildExt(build_ext):
    """build_ext that, without a working compiler, warns and leaves the compiled kernel out."""

    def run(self) -> None:
        self.failed: list[Extension] = []
        try:
            super().run()
        except BUILD_ERRORS as err:  # raised before any extension is built (no compiler for the platform)
            self.skip(err)
            self.extensions = []  # nothing for install or --inplace to copy

    def build_extensions(self) -> None:
        super().build_extensions()
        self.extensions = [ext for ext in self.extensions if ext not in self.failed]

    def build_extension(self, ext: Extension) -> None:
        try:
            super().build_extension(ext)
        except BUILD_ERRORS as err:
            self.skip(err)
            self.failed.append(ext)

    def skip(self, err: Exception) -> None:
        if os.environ.get("KINFK_REQUIRE_COMPILED") == "1":
            raise err
        why = " ".join(f"{type(err).__name__}: {err}".split())
        print(
            f"kinfk: WARNING: the compiled kernel was not built ({why}); kinfk will run its NumPy kernel instead "
            "(same results, slower: install a C compiler and reinstall for the compiled one)",
            file=sys.stderr,
        )


openmp = ["-fopenmp"] if sys.platform.startswith("linux") else []
# KINFK_TRIG=libm builds the kernel on libm's sin and cos instead of its own (kinfk/solver/_kernel_trig.h;
# `kinfk --version` says which). -ffp-contract=off: no multiply and add fused into one rounding, where
# a compiler or a CPU would (the kernel's values must not depend on either, nor differ from the NumPy kernel's).
trig = [("KINFK_TRIG_LIBM", "1")] if os.environ.get("KINFK_TRIG") == "libm" else []
contract = ["-ffp-contract=off"] if sys.platform.startswith("linux") else []
kernel = Extension(
    "kinfk.solver._kernel",
    ["kinfk/solver/_kernel.pyx"],
    depends=[
        "kinfk/solver/_kernel.pxd",
        "kinfk/solver/_kernel.h",
        "kinfk/solver/_kernel_solve.h",
        "kinfk/solver/_kernel_trig.h",
        "kinfk/solver/_kernel_ik.h",
    ],
    include_dirs=[numpy.get_include()],  # the kernel makes its single-configuration result with numpy's C API
    define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION"), *trig],
    extra_compile_args=["-O3", *contract, *openmp],
    extra_link_args=openmp,
)
setup(ext_modules=cythonize([kernel], compiler_directives={"language_level": "3"}), cmdclass={"build_ext": OptionalBuildExt})
