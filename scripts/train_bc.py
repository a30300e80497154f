#!/usr/bin/python3
"""Trains a behaviour-cloning policy from a demonstration file (axisbench.train_bc; run with --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package

from axisbench.train_bc import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
