"""python3 -m axisbench.serve: the reference policy server (as scripts/serve_policy.py)."""
from axisbench.serve.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
