"""The reference policy server (scripts/serve_policy.py), speaking openpi's websocket policy
protocol, and its policies:

    server     the websocket server: metadata, single and batched requests, timing
    faults     the testing aids (--fault KIND): which requests get which fault
    policy     what every policy is (BasePolicy) and what a learned one adds (LearnedPolicy)
    reference  the reference policies: zero, noise, oracle
    bc, dp     the learned policies: behaviour cloning, Diffusion Policy
    routing    one learned policy per task behind one server (--route TASK=CHECKPOINT)
    policies   the policy table (--policy NAME)
    cli        the command line (python3 -m axisbench.serve)
    launch     starting the server as a child process on a free port (runner, tests, soak)
"""
