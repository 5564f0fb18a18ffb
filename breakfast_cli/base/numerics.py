"""The same numerics on every x86-64 CPU: one BLAS kernel, one thread, numpy's and libm's baseline code.

A setup's figures move by millimetres with the code a library picks for the CPU it finds (issue 28):
OpenBLAS's kernel (Haswell, Sandybridge, Nehalem and Prescott each round a product their own way),
numpy's SIMD dispatch (its x86-64-v3 loops against its baseline), and glibc's libm, whose exp, log,
pow, sin and cos have FMA and AVX2 variants chosen when the program loads.  Near a tolerance a
millimetre moves an object between PE and correct, so a seed would not mean the same run on two
machines.  `pin()` sets each library's own switch before the library loads:

* OpenBLAS (numpy's copy and OpenCV's): the Prescott kernel, the generic SSE3 one that every x86-64
  CPU numpy runs on has, and one thread (results of a threaded BLAS may depend on the split);
* OpenCV: one thread (it splits an image among the machine's cores, and its results depend on it),
  its own SIMD dispatch held at SSE4.2 (`OPENCV_CPU_DISABLE` names the CPU's AVX, AVX2, FMA3, F16C
  and AVX-512 groups) and Intel IPP's code held at its SSE4.2 path (`OPENCV_IPP=sse42`): each picks
  other code for AVX2 or AVX-512 and rounds a colour conversion or a resize its own way (seen: the
  same setup gave other JSON with IPP's AVX2 code, its SSE4.2 code, and OpenCV's AVX2 loops);
* numpy: its dispatched targets above the x86-64-v2 baseline are disabled;
* glibc's libm: its AVX, AVX2, FMA and FMA4 variants are masked (`GLIBC_TUNABLES`), so the SSE2
  code runs.  The loader reads this once, when the process starts, so the `breakfast` executable
  starts itself again with it set (`reexec_pinned`, about 30 ms) and every child inherits it.

The program's choice wins over the environment's (`OPENBLAS_CORETYPE`, `*_NUM_THREADS`,
`NPY_DISABLE_CPU_FEATURES`): the kernel it picks is safe on every x86-64 CPU, including those on
which a machine sets OPENBLAS_CORETYPE to keep an old OpenBLAS off a kernel that crashes there.
`BREAKFAST_NUMERICS=native` leaves all of it to the environment: a user's own kernel and thread
counts are honoured, and a seed is then reproducible on that machine only.  Other platforms
(macOS, arm64) get the BLAS and thread pins; their libm and SIMD differ by design.

This module must not import numpy: it runs before numpy loads.
"""

from __future__ import annotations

import os
import platform
import sys

NATIVE = "native"
CORETYPE = "Prescott"
THREADS = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"}
# OpenCV splits an image among as many threads as the machine has cores, and its results depend on
# the split (seen: one thread against two gave other JSON); read when cv2 loads.
OPENCV_THREADS = {"OPENCV_FOR_THREADS_NUM": "1"}
# SSE4.2 is numpy 2.x's own baseline (x86-64-v2), so every CPU that runs this program has its code.
OPENCV_IPP = "sse42"
# OpenCV's names for the dispatch targets above SSE4.2, each with the /proc/cpuinfo flags that mean the
# CPU has it (OpenCV warns on stderr when told to disable one the CPU lacks, so only present ones are named).
OPENCV_ABOVE_SSE42 = (("AVX", {"avx"}), ("FP16", {"f16c"}), ("AVX2", {"avx2"}), ("FMA3", {"fma"}),
                      ("AVX512F", {"avx512f"}),
                      ("AVX512-SKX", {"avx512f", "avx512cd", "avx512bw", "avx512dq", "avx512vl"}))
# numpy 2.x names its dispatch targets by x86-64 level; 1.x by feature.  Names it does not know are ignored.
NUMPY_ABOVE_BASELINE = ("X86_V3 X86_V4 AVX512_ICL AVX512_SPR AVX512_SKX AVX512_CLX AVX512_CNL AVX512_KNL "
                        "AVX512_KNM AVX512F AVX512CD AVX2 FMA3 F16C AVX")
# glibc >= 2.33 spells the CPU features plainly; 2.26-2.32 with _Usable.  Unknown names are ignored.
LIBM_MASK = "glibc.cpu.hwcaps=" + ",".join(f"-{f}" for f in (
    "AVX", "AVX2", "FMA", "FMA4", "AVX_Usable", "AVX2_Usable", "FMA_Usable", "FMA4_Usable"))
PINNED_VARIABLES = (*THREADS, *OPENCV_THREADS, "OPENBLAS_CORETYPE", "NPY_DISABLE_CPU_FEATURES", "GLIBC_TUNABLES",
                    "OPENCV_IPP", "OPENCV_CPU_DISABLE")
REEXEC_MARK = "BREAKFAST_NUMERICS_REEXEC"  # set when the entry started itself again: never twice

# The loader read GLIBC_TUNABLES when this process started; os.environ is still that, until pin() runs.
_LIBM_AT_START = LIBM_MASK in os.environ.get("GLIBC_TUNABLES", "").split(":")
_state = {"pinned": None, "numpy_loaded_first": None}
_BEFORE_PIN = {k: os.environ.get(k) for k in PINNED_VARIABLES}  # what the environment asked for


def environment_before_pin() -> dict:
    """The pinned variables as the environment set them before pin() (None: unset)."""
    return dict(_BEFORE_PIN)


def wanted(env=None) -> bool:
    """Whether a process with `env` (this one's by default) pins its numerics: no
    BREAKFAST_NUMERICS=native in it."""
    return (os.environ if env is None else env).get("BREAKFAST_NUMERICS", "").strip().lower() != NATIVE


def is_x86_64_linux() -> bool:
    return sys.platform.startswith("linux") and platform.machine().lower() in ("x86_64", "amd64")


def cpu_flags() -> set[str]:
    """The CPU's feature flags as Linux lists them (empty where there is no /proc/cpuinfo)."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith("flags"):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


def opencv_disabled(flags: set[str]) -> str:
    """OPENCV_CPU_DISABLE's value for a CPU with `flags`: its OpenCV dispatch targets above SSE4.2."""
    return ",".join(name for name, needs in OPENCV_ABOVE_SSE42 if needs <= flags)


def pinned_env(env: dict | None = None) -> dict:
    """The variables that pin a process started with `env` (a copy of os.environ by default)."""
    env = dict(os.environ if env is None else env)
    if not wanted(env):
        return env
    env.update(THREADS)
    env.update(OPENCV_THREADS)
    env["OPENBLAS_CORETYPE"] = CORETYPE
    env["NPY_DISABLE_CPU_FEATURES"] = NUMPY_ABOVE_BASELINE
    if is_x86_64_linux():
        env["OPENCV_IPP"] = OPENCV_IPP
        disabled = opencv_disabled(cpu_flags())
        if disabled:
            env["OPENCV_CPU_DISABLE"] = disabled
        else:
            env.pop("OPENCV_CPU_DISABLE", None)
        tunables = env.get("GLIBC_TUNABLES", "")
        if LIBM_MASK not in tunables.split(":"):
            env["GLIBC_TUNABLES"] = f"{tunables}:{LIBM_MASK}" if tunables else LIBM_MASK
    return env


def libm_pinned() -> bool:
    """Whether the loader started this process with libm's baseline code (GLIBC_TUNABLES read at start)."""
    return _LIBM_AT_START


def pin() -> None:
    """Pin this process's BLAS kernel and threads and numpy's dispatch (idempotent; before numpy loads),
    and set libm's mask for every process it starts."""
    if _state["pinned"] is not None:
        return
    _state["pinned"] = wanted()
    _state["numpy_loaded_first"] = "numpy" in sys.modules
    if not _state["pinned"]:
        return
    os.environ.update(pinned_env())
    if _state["numpy_loaded_first"]:  # too late for the kernel; the threads can still be limited
        try:
            from threadpoolctl import threadpool_limits
        except ImportError:
            return
        threadpool_limits(limits=1)


def _computes_nothing(args: list[str]) -> bool:
    """A shell completing a word, --version or --help alone: nothing numeric runs, so no second start."""
    if any(name.startswith("_BREAKFAST_COMPLETE") for name in os.environ):
        return True
    return len(args) == 1 and args[0] in ("--version", "--help", "-h")


def reexec_pinned() -> None:
    """Start this program again with libm pinned, if it was not started so (the `breakfast` entry's
    first step; it returns when there is nothing to do).  Child processes inherit the environment."""
    if not wanted() or not is_x86_64_linux() or _LIBM_AT_START or REEXEC_MARK in os.environ:
        return
    argv = list(getattr(sys, "orig_argv", []) or [])
    if not argv or "numpy" in sys.modules or _computes_nothing(sys.argv[1:]):
        return
    env = pinned_env()
    env[REEXEC_MARK] = "1"
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        os.execve(sys.executable, [sys.executable, *argv[1:]], env)
    except (OSError, ValueError, AttributeError):  # cannot start again: run on, with the BLAS pins alone
        os.environ[REEXEC_MARK] = "0"


def label() -> str:
    """How this process's numerics were chosen, for a run's environment: "pinned" (the same
    figures on every x86-64 machine), "pinned but libm" (a process not started pinned, such as a
    script that did not call reexec_pinned) or "native" (BREAKFAST_NUMERICS=native)."""
    if not wanted():
        return NATIVE
    return "pinned" if libm_pinned() or not is_x86_64_linux() else "pinned but libm"


def status() -> dict:
    """What this process runs with (for `--version --json`, tests and benches). Imports numpy."""
    pin()
    import numpy  # noqa: F401 - loads the BLAS so its kernel can be read

    doc = {"pinned": bool(_state["pinned"]), "numpy_loaded_first": _state["numpy_loaded_first"],
           "libm_baseline": libm_pinned() if is_x86_64_linux() else None,
           "env": {k: os.environ.get(k) for k in PINNED_VARIABLES},
           "pid": os.getpid()}
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        doc["pools"] = None
    else:
        doc["pools"] = [{"api": p["internal_api"], "num_threads": p["num_threads"],
                         "kernel": p.get("architecture"), "library": os.path.basename(p["filepath"])}
                        for p in threadpool_info()]
    doc["opencv"] = _opencv_status()
    return doc


# cv::CpuFeatures numbers (OpenCV's core/cvdef.h) of the dispatch targets pinned off.
_OPENCV_FEATURE_IDS = {"AVX": 10, "AVX2": 11, "FMA3": 12, "AVX512-SKX": 256}


def _opencv_status() -> dict | None:
    """The IPP code OpenCV runs and which of its dispatch targets above SSE4.2 are on."""
    try:
        import cv2
    except ImportError:
        return None
    return {"ipp": cv2.ipp.getIppVersion() if cv2.ipp.useIPP() else None,
            "dispatch_on": [n for n, i in _OPENCV_FEATURE_IDS.items() if cv2.checkHardwareSupport(i)]}
