"""Build of the C kernels (kinchain._ckernels, sources in src/kinchain/_c); everything else
is in pyproject.toml.

OpenMP (all cores for large batches) is used when the compiler supports it; without it the
kernels run on one thread and give the same results.
"""

import os
import tempfile

import numpy
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

FLAGS = ["-O3", "-ffp-contract=off", "-fno-math-errno", "-std=c11", "-Wall", "-Wextra"]


def _supports(compiler, flag: str) -> bool:
    """Whether ``compiler`` compiles and links a C file with ``flag``."""
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "probe.c")
        with open(src, "w") as f:
            f.write("#include <omp.h>\nint main(void) { return omp_get_max_threads() < 0; }\n")
        try:
            objs = compiler.compile([src], output_dir=tmp, extra_postargs=[flag])
            compiler.link_executable(objs, "probe", output_dir=tmp, extra_postargs=[flag])
        except Exception:
            return False
    return True


class BuildExt(build_ext):
    def build_extensions(self) -> None:
        unix = self.compiler.compiler_type == "unix"
        openmp = unix and _supports(self.compiler, "-fopenmp")
        for ext in self.extensions:
            if unix:
                ext.extra_compile_args += FLAGS + (["-fopenmp"] if openmp else [])
                ext.extra_link_args += ["-fopenmp"] if openmp else []
        super().build_extensions()


setup(
    ext_modules=[
        Extension(
            "kinchain._ckernels",
            [f"src/kinchain/_c/{name}.c" for name in ("module", "kinematics", "closed_form", "ik")],
            include_dirs=[numpy.get_include()],
            define_macros=[("NPY_TARGET_VERSION", "NPY_1_22_API_VERSION")],
        )
    ],
    cmdclass={"build_ext": BuildExt},
)
