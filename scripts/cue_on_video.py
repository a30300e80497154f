#!/usr/bin/python3
"""Draws AxisGuide (or any cue) on a real robot's camera video (axisbench.cue_video; --help)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[1] / "python"))  # the package

from axisbench.cue_video import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
