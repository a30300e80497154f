"""The compiled module, axisbench._native, loaded on first use from the build
(axisbench.paths.NATIVE_DIR): `scripts/build.sh` makes it with the `axisbench` binary, from the
same C++ (src/python). Its errors: Error (a RuntimeError) and InputError (bad input, the
message names it: an Error and a ValueError)."""

import importlib.machinery
import importlib.util
import sys

from axisbench.paths import NATIVE_DIR

_module = None


def load():
    """The module, loaded once. Raises ImportError naming where it looked and how to build it."""
    global _module
    if _module is not None:
        return _module
    if "axisbench._native" in sys.modules:
        _module = sys.modules["axisbench._native"]
        return _module
    suffixes = importlib.machinery.EXTENSION_SUFFIXES
    found = [NATIVE_DIR / f"_native{s}" for s in suffixes if (NATIVE_DIR / f"_native{s}").is_file()]
    if not found:
        raise ImportError(f"axisbench: the compiled module _native{suffixes[0]} is not in "
                          f"{NATIVE_DIR}: build it with scripts/build.sh (it needs pybind11-dev "
                          f"and python3-dev), or set AXISBENCH_NATIVE_DIR")
    loader = importlib.machinery.ExtensionFileLoader("axisbench._native", str(found[0]))
    spec = importlib.util.spec_from_file_location("axisbench._native", found[0], loader=loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules["axisbench._native"] = module
    loader.exec_module(module)
    _module = module
    return module
