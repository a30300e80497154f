"""The one place that decides which CPU code paths torch's numeric kernels take, and that says
which ones ran.

torch, its oneDNN convolutions and whatever BLAS it is linked with choose their kernels by the
CPU they find: on a machine with AVX-512 a convolution sums in another order than on one with
AVX2 only, so the same training run gives other weights there (a loss of 0.3966 against 0.3969
after two epochs, and study results that moved by a few rollouts). `pin()` sets every library's
"use at most this instruction set" switch to AVX2, which every x86-64 CPU of the last decade has,
before torch is loaded; with it a seed gives the same weights, bit for bit, on any x86-64 CPU
with AVX2 (tests/python/test_numerics.py trains twice, asking once for the widest ISA and once
for AVX2, and compares the tensors).

The pin costs little on these small networks (AVX-512 convolutions are faster on big ones). To
run with the machine's own kernels instead, set AXISBENCH_NATIVE_CPU=1: nothing is pinned and
`provenance()` says so. The thread count is the caller's (train_bc --threads, serve_policy
--threads): a reduction split over another number of threads rounds differently too.

Import this module, call `pin()` (or `import_torch()`), then import torch: once torch's
libraries are loaded the switches no longer act, so `pin()` refuses to run after torch.
"""

import os
import platform
import sys

OPT_OUT = "AXISBENCH_NATIVE_CPU"  # "1": leave the kernels' choice to the libraries

# Each library's switch and the value that caps it at AVX2 (Haswell's instruction set).
PINNED_ENV = {
    "ATEN_CPU_CAPABILITY": "avx2",   # torch's own vectorised kernels (reductions, elementwise)
    "ONEDNN_MAX_CPU_ISA": "AVX2",    # oneDNN: convolutions, linear layers
    "DNNL_MAX_CPU_ISA": "AVX2",      # the same switch under oneDNN's older name
    "OPENBLAS_CORETYPE": "Haswell",  # OpenBLAS, where it is the BLAS torch loads
    "MKL_ENABLE_INSTRUCTIONS": "AVX2",  # MKL, where a torch build links it
    "MKL_CBWR": "AVX2",              # and MKL's conditional numerical reproducibility mode
}

_state = {"pinned": None}  # None: pin() not called yet


def native_requested() -> bool:
    return os.environ.get(OPT_OUT) == "1"


def pin() -> bool:
    """Caps every CPU-dispatched kernel library at AVX2 (unless AXISBENCH_NATIVE_CPU=1), whatever
    the environment asked for. Idempotent. Returns whether it pinned. Raises RuntimeError when
    torch was imported first: its libraries have then already chosen."""
    if _state["pinned"] is not None:
        return _state["pinned"]
    if "torch" in sys.modules and not all(os.environ.get(k) == v for k, v in PINNED_ENV.items()):
        raise RuntimeError("axisbench.numerics.pin() must run before torch is imported "
                           "(import axisbench.bc_model, or call numerics.import_torch())")
    pinned = not native_requested()  # (torch loaded already is fine if a parent pinned it)
    if pinned:
        os.environ.update(PINNED_ENV)
    _state["pinned"] = pinned
    return pinned


def import_torch():
    """pin(), then torch (the module)."""
    pin()
    import torch
    return torch


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _cpu_flags() -> list:
    """The vector extensions of this CPU that the kernels could use."""
    wanted = ("avx", "avx2", "fma", "avx512f", "avx512bw", "avx512vl", "avx512_vnni",
              "avx512_bf16", "amx_tile")
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("flags"):
                    have = set(line.split(":", 1)[1].split())
                    return [w for w in wanted if w in have]
    except OSError:
        pass
    return []


def _loaded_libraries(needles) -> list:
    """Paths of the shared libraries mapped into this process whose names hold a needle."""
    found = set()
    try:
        with open("/proc/self/maps") as f:
            for line in f:
                path = line.rsplit(None, 1)[-1]
                name = os.path.basename(path)
                if path.startswith("/") and any(n in name for n in needles):
                    found.add(os.path.realpath(path))
    except OSError:
        pass
    return sorted(found)


def provenance() -> dict:
    """What the numbers were computed on: the CPU, the instruction set the kernels were allowed,
    the thread count, and the versions of the libraries that compute them. Recorded in every
    checkpoint and study summary."""
    out = {"cpu_model": _cpu_model(), "cpu_flags": _cpu_flags(),
           "kernel_isa": "avx2 (pinned)" if _state["pinned"] else "native",
           "pinned_env": {k: os.environ.get(k) for k in PINNED_ENV},
           "python": platform.python_version()}
    try:
        import numpy
        out["numpy"] = numpy.__version__
    except ImportError:
        pass
    torch = sys.modules.get("torch")
    if torch is not None:
        out["torch"] = torch.__version__
        out["torch_threads"] = torch.get_num_threads()
        config = torch.__config__.show()
        for line in config.splitlines():
            line = line.strip(" -")
            if line.startswith("CPU capability usage:"):
                out["torch_cpu_capability"] = line.split(":", 1)[1].strip()
            elif line.startswith("Intel(R) MKL-DNN") or line.startswith("Intel(R) oneDNN"):
                out["onednn"] = line
        out["blas"] = [os.path.basename(p) for p in _loaded_libraries(("blas", "mkl_rt", "blis"))]
    return out
