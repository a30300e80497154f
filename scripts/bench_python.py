#!/usr/bin/python3
"""What axisbench costs from Python (axisbench.bench_python; run with --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package

from axisbench.bench_python import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
