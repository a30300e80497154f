#!/usr/bin/python3
"""The reference policy server (openpi's websocket protocol) (axisbench.serve; run with --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package

from axisbench.serve.cli import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
