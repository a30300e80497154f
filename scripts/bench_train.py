#!/usr/bin/python3
"""Where a BC training step's time goes (axisbench.bench_train; run with --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package

from axisbench.bench_train import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
