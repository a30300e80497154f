"""axisbench's Python side: the wire protocol (protocol), the reference policy server and its
policies (serve), the behaviour-cloning model and its trainer (bc_model, train_bc), the demo file
checker (inspect_demos), the study runner and its summaries (experiments), the checkout's paths
(paths) and the CPU-kernel pin that makes training reproduce across machines (numerics).

The executables in scripts/ are thin launchers of these modules. Importing the package loads
nothing heavy: torch comes in with bc_model, after numerics has pinned its kernels."""

__version__ = "0.1.0"
