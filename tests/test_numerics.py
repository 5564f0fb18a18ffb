"""Same seed, same table, on any x86-64 machine: the numerics a CPU would choose are pinned (base/numerics.py).

Other CPUs are emulated on this one, each only in a child process the test starts, and only with
what this CPU supports: OpenBLAS told to run another kernel, numpy without its AVX2 and AVX-512
loops, glibc's libm without its FMA and AVX2 code, a user's own BLAS thread count, OpenCV with the
threads of a machine with more cores, its own loops and Intel IPP's code without AVX2 or AVX-512.  The
emulations are grouped into as few children as can hold them (`grouped`); under each, one
realistic setup through the `breakfast` executable must print byte-identical JSON, timings aside.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from breakfast_cli.base import numerics

FLAGS = numerics.cpu_flags()  # as the program reads them to pick OpenCV's pins

# OpenBLAS kernels and the CPU flags each needs (OpenBLAS's driver/others/dynamic.c).
KERNELS = {"Core2": {"ssse3"}, "Nehalem": {"sse4_2"}, "Sandybridge": {"avx"}, "Haswell": {"avx2", "fma"},
           "Zen": {"avx2", "fma"}, "SkylakeX": {"avx512f", "avx512bw", "avx512vl"}}


def emulated_cpus() -> dict[str, dict]:
    """name -> the environment a child starts with to behave as another CPU would."""
    out = {f"OpenBLAS picks {k}": {"OPENBLAS_CORETYPE": k} for k, needs in KERNELS.items() if needs <= FLAGS}
    if "avx2" in FLAGS:
        out["numpy without AVX2 (x86-64-v2)"] = {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR"}
    if "avx512f" in FLAGS:
        out["numpy without AVX-512"] = {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR"}
    if "fma" in FLAGS:
        out["libm without FMA and AVX2"] = {"GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX2,-FMA"}
    out["two BLAS threads"] = {"OPENBLAS_NUM_THREADS": "2", "OMP_NUM_THREADS": "2"}
    out["OpenCV on a four-core machine"] = {"OPENCV_FOR_THREADS_NUM": "4"}
    # an older CPU than this one, as OpenCV sees it (each gave other JSON before OpenCV was pinned);
    # only features this CPU has are named, as OpenCV warns on stderr of any other
    if {"avx2", "fma"} <= FLAGS:
        out["OpenCV's loops without AVX2"] = {"OPENCV_CPU_DISABLE": "AVX2,FMA3"}
        out["IPP without AVX2"] = {"OPENCV_IPP": "sse42"}
    if "avx512f" in FLAGS:
        out["IPP without AVX-512"] = {"OPENCV_IPP": "avx2"}
    return out


def grouped(cpus: dict[str, dict]) -> dict[str, dict]:
    """The emulations merged into as few children as can hold them: each sets other variables, so one
    child can stand for several CPUs at once (a kernel each, the rest shared out among them); a
    difference names its group, whose parts bench_numerics.py runs one by one."""
    groups: list[tuple[list[str], dict]] = []
    for name, extra in cpus.items():
        home = next((g for g in sorted(groups, key=lambda g: len(g[0])) if not set(g[1]) & set(extra)), None)
        if home is None:
            groups.append(([name], dict(extra)))
        else:
            home[0].append(name)
            home[1].update(extra)
    return {" + ".join(names): extra for names, extra in groups}


def clean_env(**extra) -> dict:
    """This environment as the shell handed it over, before importing breakfast_cli pinned anything
    (a machine's own OPENBLAS_* stay as it set them), with `extra` set for the child alone."""
    env = {k: v for k, v in os.environ.items() if k not in (numerics.REEXEC_MARK, "BREAKFAST_NUMERICS")}
    for k, v in numerics.environment_before_pin().items():
        env.pop(k, None)
        if v is not None:
            env[k] = v
    tunables = [t for t in env.get("GLIBC_TUNABLES", "").split(":") if t and t != numerics.LIBM_MASK]
    env.pop("GLIBC_TUNABLES", None)
    if tunables:
        env["GLIBC_TUNABLES"] = ":".join(tunables)
    env.update(extra)
    return env


def child_status(env: dict) -> dict:
    """base/numerics.status() of a child started as the `breakfast` entry starts (pinned libm included)."""
    code = ("from breakfast_cli.base import numerics; numerics.reexec_pinned(); import json; "
            "print(json.dumps(numerics.status()))")
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def test_the_program_pins_one_kernel_and_one_thread_whatever_the_environment_says():
    mine = {"OPENCV_IPP": "avx2", "OPENCV_CPU_DISABLE": ""} if "avx2" in FLAGS else {}
    st = child_status(clean_env(OPENBLAS_CORETYPE="Haswell" if "avx2" in FLAGS else "Nehalem",
                                OPENBLAS_NUM_THREADS="2", **mine))
    assert st["pinned"] and st["env"]["OPENBLAS_CORETYPE"] == numerics.CORETYPE
    assert {p["num_threads"] for p in st["pools"]} == {1}
    # OpenBLAS names its generic SSE3 kernel after the first CPU it stands for
    assert {p["kernel"] for p in st["pools"]} <= {"Prescott", "Katmai"}
    if numerics.is_x86_64_linux():
        assert st["libm_baseline"] is True
        assert st["opencv"]["dispatch_on"] == [] and "SSE4.2" in st["opencv"]["ipp"]


@pytest.mark.skipif(not ({"sse4_2"} <= FLAGS), reason="needs a CPU with SSE4.2 to pick another kernel")
def test_native_honours_the_users_own_kernel_and_threads():
    st = child_status(clean_env(BREAKFAST_NUMERICS="native", OPENBLAS_CORETYPE="Nehalem", OPENBLAS_NUM_THREADS="2"))
    assert not st["pinned"] and st["libm_baseline"] is False
    assert {p["kernel"] for p in st["pools"]} == {"Nehalem"}  # the emulation is real: the kernel did change
    assert {p["num_threads"] for p in st["pools"]} == {2}


def test_pinned_env_keeps_a_users_other_tunables_and_native_changes_nothing():
    env = numerics.pinned_env({"GLIBC_TUNABLES": "glibc.malloc.check=3", "PATH": "/bin"})
    if numerics.is_x86_64_linux():
        assert env["GLIBC_TUNABLES"] == "glibc.malloc.check=3:" + numerics.LIBM_MASK
    assert env["OPENBLAS_CORETYPE"] == "Prescott" and env["OPENBLAS_NUM_THREADS"] == "1"
    mine = {"BREAKFAST_NUMERICS": "native", "OPENBLAS_CORETYPE": "Haswell"}
    assert numerics.pinned_env(mine) == mine


# The OpenCV calls whose results were seen to depend on the CPU's code here: a float image's linear
# resize and Sobel (IPP's AVX2 code against its SSE4.2 code) and a float image's HSV (OpenCV's own
# AVX2 loops against its SSE4.2 ones).  A realistic setup did not show them; a walled-in object did.
_OPENCV_PROBE = """
from breakfast_cli.base import numerics; numerics.reexec_pinned()
import hashlib, numpy as np, cv2
rng = np.random.default_rng(0)
img = rng.random((120, 160, 3)).astype(np.float32)
outs = [cv2.resize(img, (97, 71), interpolation=cv2.INTER_LINEAR), cv2.Sobel(img, cv2.CV_32F, 1, 0, ksize=3),
        cv2.cvtColor(img, cv2.COLOR_RGB2HSV)]
print(hashlib.sha256(b"".join(np.ascontiguousarray(o).tobytes() for o in outs)).hexdigest())
"""


def test_opencv_computes_the_same_under_every_emulated_cpu():
    cpus = {"this CPU": {}, **{k: v for k, v in emulated_cpus().items() if "OpenCV" in k or "IPP" in k}}
    seen = {}
    for name, extra in cpus.items():
        done = subprocess.run([sys.executable, "-c", _OPENCV_PROBE], env=clean_env(**extra), capture_output=True,
                              text=True, timeout=120)
        assert done.returncode == 0 and not done.stderr.strip(), done.stderr  # OpenCV warned of nothing
        seen[name] = done.stdout.strip()
    differ = [name for name, digest in seen.items() if digest != seen["this CPU"]]
    assert not differ, f"OpenCV computed otherwise under: {differ}"


def _setup_json(env: dict, home: Path) -> str:
    done = subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(home), "serve", "milk-in-a-cup",
                           "--sim", "--seed", "0", "--json"], env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    doc.pop("wall_seconds"), doc.pop("timing")
    return json.dumps(doc, sort_keys=True)


@pytest.mark.slow  # one realistic setup under each emulated CPU
def test_the_same_seed_gives_the_same_json_under_every_emulated_cpu(tmp_path):
    taught = tmp_path / "taught"
    subprocess.run([sys.executable, "-m", "breakfast_cli", "--home", str(taught), "teach", "--from-file",
                    "paper-7"], env=clean_env(), check=True, capture_output=True, timeout=120)
    runs = {"this CPU": {}, **grouped(emulated_cpus())}
    assert len(emulated_cpus()) >= 3, f"too few CPUs to emulate here: {sorted(runs)}"
    seen = {}
    for name, extra in runs.items():
        home = tmp_path / f"home-{len(seen)}"
        shutil.copytree(taught, home)
        seen[name] = _setup_json(clean_env(**extra), home)
    reference = seen["this CPU"]
    assert json.loads(reference)["sim_seconds"] > 10  # a real setup ran
    differ = [name for name, doc in seen.items() if doc != reference]
    assert not differ, f"these emulated CPUs printed other JSON than this one: {differ}"
