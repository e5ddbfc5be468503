"""Build of the C kernels (kinchain._ckernels, sources in src/kinchain/_c); everything else
is in pyproject.toml.

Compilers: gcc and clang (Linux, macOS) get ``FLAGS`` and a persistent pool of POSIX
threads (src/kinchain/_c/parallel.c, reset in a forked child); on the build machine gcc's
``target_clones`` is probed (the batch kernels compiled for AVX-512, AVX2 and baseline
x86-64, picked at load time; without it, baseline code only). MSVC (Windows) gets
``MSVC_FLAGS`` only: C11 with its atomics, no threads (one thread per call), no clones;
chain.h guards its gcc attributes with macros.
Results are the same everywhere: no fast-math and no FMA contraction.

The sources of the one extension compile in parallel, one compiler process per core
(distutils compiles an extension's sources one after another; ``KINCHAIN_BUILD_JOBS=1``
restores that).
"""

import os
import tempfile
from concurrent.futures import ThreadPoolExecutor

import numpy
from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

# The kernels (plain C, src/kinchain/_c) and their Python bindings (src/kinchain/_c/py, the
# only sources that include Python.h and numpy), by their paths under src/kinchain/_c.
SOURCES = (
    "py/module",
    "py/convert",
    "py/bind_kinematics",
    "py/bind_closed_form",
    "py/bind_branches",
    "py/bind_tree",
    "py/bind_ik",
    "py/bind_six_r",
    "py/bind_srs",
    "py/bind_search_1d",
    "parallel",
    "kinematics",
    "second_order",
    "closed_form",
    "branches",
    "leg",
    "tree",
    "ik",
    "six_r",
    "srs",
    "search_1d",
)
HEADERS = (  # in the sdist through MANIFEST.in
    "py/bindings",
    "py/convert",
    "chain",
    "closed_form",
    "kinchain",
    "limits",
    "parallel",
    "pose_error",
    "six_r_algebra",
    "six_r_quartic",
)
FLAGS = ["-O3", "-ffp-contract=off", "-fno-math-errno", "-std=c11", "-Wall", "-Wextra"]
MSVC_FLAGS = ["/O2", "/fp:precise", "/std:c11", "/experimental:c11atomics"]
CLONES_PROBE = (
    '__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))\n'
    "static int f(int x) { return 2 * x; }\n"
    "int main(void) { return f(0); }\n"
)


def _builds(compiler, code: str, flags: list[str]) -> bool:
    """Whether ``compiler`` compiles and links the C program ``code`` with ``flags``."""
    with tempfile.TemporaryDirectory() as tmp:
        src = os.path.join(tmp, "probe.c")
        with open(src, "w") as f:
            f.write(code)
        try:
            objs = compiler.compile([src], output_dir=tmp, extra_postargs=flags)
            compiler.link_executable(objs, "probe", output_dir=tmp, extra_postargs=flags)
        except Exception:
            return False
    return True


def _jobs() -> int:
    """Compiler processes at once: KINCHAIN_BUILD_JOBS, else the cores this process may use."""
    given = os.environ.get("KINCHAIN_BUILD_JOBS", "")
    if given.isdigit() and int(given) > 0:
        return int(given)
    cores = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else None
    return len(cores) if cores else os.cpu_count() or 1


def _parallel_compile(compile_one):
    """``compiler.compile`` with each source in its own compiler process, ``_jobs()`` at once
    (the objects come back in the order of the sources, as distutils returns them)."""

    def compile_all(sources, *args, **kwargs):
        jobs = min(_jobs(), len(sources))
        if jobs <= 1:
            return compile_one(sources, *args, **kwargs)
        with ThreadPoolExecutor(jobs) as pool:
            parts = pool.map(lambda src: compile_one([src], *args, **kwargs), sources)
            return [obj for objs in parts for obj in objs]

    return compile_all


class BuildExt(build_ext):
    def build_extensions(self) -> None:
        kind = self.compiler.compiler_type
        if kind == "unix":
            self.compiler.compile = _parallel_compile(self.compiler.compile)
        clones = kind == "unix" and _builds(self.compiler, CLONES_PROBE, ["-Werror"])
        for ext in self.extensions:
            if kind == "unix":
                ext.extra_compile_args += FLAGS + ["-pthread"]
                ext.extra_link_args += ["-pthread"]
            elif kind == "msvc":
                ext.extra_compile_args += MSVC_FLAGS
            if not clones:  # chain.h then compiles one baseline version
                ext.define_macros.append(("CLONES", ""))
        super().build_extensions()


setup(
    ext_modules=[
        Extension(
            "kinchain._ckernels",
            [f"src/kinchain/_c/{name}.c" for name in SOURCES],
            depends=[f"src/kinchain/_c/{name}.h" for name in HEADERS],
            include_dirs=[numpy.get_include()],
            define_macros=[("NPY_TARGET_VERSION", "NPY_1_22_API_VERSION")],
        )
    ],
    cmdclass={"build_ext": BuildExt},
)
