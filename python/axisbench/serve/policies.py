"""The policy table: --policy NAME serves POLICIES[NAME]; one row per policy."""

from axisbench.serve.bc import BCPolicy
from axisbench.serve.dp import DPPolicy
from axisbench.serve.reference import NoisePolicy, OraclePolicy, ZeroPolicy
from axisbench.serve.routing import RoutedPolicy

POLICIES = {cls.name: cls for cls in (ZeroPolicy, NoisePolicy, OraclePolicy, BCPolicy, DPPolicy)}


def make_policy(args):
    """The policy the command line asks for: --policy's, or one of its kind per --route."""
    kind = POLICIES[args.policy]
    return RoutedPolicy(args, kind) if args.route else kind(args)
