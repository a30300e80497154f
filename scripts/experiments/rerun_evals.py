#!/usr/bin/python3
"""Reruns a study cache's BC evaluations with eval --batch K (axisbench.experiments.rerun_evals)."""
import pathlib
import site

site.addsitedir(str(pathlib.Path(__file__).resolve().parents[2] / "python"))  # the package

from axisbench.experiments.rerun_evals import main  # noqa: E402

if __name__ == "__main__":
    raise SystemExit(main())
