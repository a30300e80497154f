#!/usr/bin/python3
"""Runs a study file end to end (axisbench.experiments.run; run with --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[2] / "python"))  # the package

from axisbench.experiments.run import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
