#!/usr/bin/python3
"""Fuzzes axisbench.make's step/reset arguments (axisbench.env_fuzz; run with --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package

from axisbench.env_fuzz import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
