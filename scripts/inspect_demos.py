#!/usr/bin/python3
"""Checks and summarises a demonstration file (axisbench.inspect_demos; run with --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package

from axisbench.inspect_demos import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
