"""axisbench's Python side: the harness as a library (make, make_vec, make_env, evaluate, and the
suite, cue and robot modules, all from the compiled module axisbench._native that the build
makes from the same C++), the wire protocol (protocol), the reference policy server and its
policies (serve), the behaviour-cloning model and its trainer (bc_model, train_bc), the demo file
checker (inspect_demos), the study runner and its summaries (experiments), the checkout's paths
(paths) and the CPU-kernel pin that makes training reproduce across machines (numerics).

The executables in scripts/ are thin launchers of these modules. Importing the package loads
nothing heavy: the compiled module comes in with the first make/evaluate/cue call, torch with
bc_model, after numerics has pinned its kernels. Where gymnasium is installed, the
axisbench/<Task>-v0 ids are registered on import (their entry point loads nothing until made)."""

import importlib
import importlib.util

__version__ = "0.1.0"

# name -> (module, attribute): what `axisbench.X` loads on first use (PEP 562).
_LAZY = {
    "make": ("axisbench.env", "make"),
    "make_vec": ("axisbench.env", "make_vec"),
    "make_env": ("axisbench.env", "make_env"),
    "register_envs": ("axisbench.env", "register_envs"),
    "evaluate": ("axisbench.evaluation", "evaluate"),
    "InputError": ("axisbench.native", "InputError"),
    "Error": ("axisbench.native", "Error"),
}


def __getattr__(name):
    if name in _LAZY:
        module, attr = _LAZY[name]
        if module == "axisbench.native":
            return getattr(importlib.import_module(module).load(), attr)
        return getattr(importlib.import_module(module), attr)
    if name in ("suite", "cue", "robot"):
        return importlib.import_module(f"axisbench.{name}")
    raise AttributeError(f"module 'axisbench' has no attribute {name!r}")


if importlib.util.find_spec("gymnasium") is not None:
    importlib.import_module("axisbench.env").register_envs()
