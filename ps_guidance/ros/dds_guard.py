"""Keep DDS traffic on this machine.

Every process of this project that starts DDS (nodes, the recorder, the demo
runner, tests, benchmarks) calls :func:`require_loopback` before
``rclpy.init()``. It refuses to start unless

* ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is ``LOCALHOST`` (rmw then discovers and
  talks to participants on this host only), and
* ``ROS_DOMAIN_ID`` is set to an integer in 0..101 (a private domain, so runs
  of different users or tests do not see each other),

unless the operator deliberately opts out with ``PS_GUIDANCE_ALLOW_NETWORK=1``
(for a real deployment on a vehicle network; never set by tests or CI).
:func:`loopback_environment` gives the variables a child process needs,
including a Cyclone DDS configuration bound to ``lo`` with multicast off.
"""
from __future__ import annotations

import os

ALLOW_NETWORK_VARIABLE = "PS_GUIDANCE_ALLOW_NETWORK"

#: Cyclone DDS (the independent peer used by tests) on the loopback interface,
#: multicast disabled, unicast discovery of 127.0.0.1 only.
CYCLONEDDS_LOOPBACK_URI = (
    '<CycloneDDS><Domain Id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces>'
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>60</MaxAutoParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers>"
    "</Discovery>"
    # Fast DDS 3.2 announces XTypes type objects for sequences that Cyclone 11
    # rejects as invalid, after which it will not match; fall back to matching
    # by type name (Cyclone's compatibility option for this). 1.15 is eProsima's
    # RTPS vendor id (Fast DDS).
    "<Compatibility><IgnoreTypeInformation>1.15</IgnoreTypeInformation></Compatibility></Domain></CycloneDDS>"
)

DEFAULT_DOMAIN_ID = 77


class NetworkGuardError(RuntimeError):
    """DDS would be allowed to leave this machine; refusing to start."""


def loopback_problems(environ: dict[str, str] | None = None) -> list[str]:
    """Return what is wrong with ``environ`` for loopback-only DDS (empty = fine)."""
    env = os.environ if environ is None else environ
    problems = []
    if env.get("ROS_AUTOMATIC_DISCOVERY_RANGE") != "LOCALHOST":
        problems.append(
            f"ROS_AUTOMATIC_DISCOVERY_RANGE is {env.get('ROS_AUTOMATIC_DISCOVERY_RANGE')!r}, must be 'LOCALHOST'"
        )
    if env.get("ROS_STATIC_PEERS"):
        problems.append("ROS_STATIC_PEERS is set; static peers could be off this machine")
    domain = env.get("ROS_DOMAIN_ID")
    try:
        domain_ok = domain is not None and 0 <= int(domain) <= 101
    except ValueError:
        domain_ok = False
    if not domain_ok:
        problems.append(f"ROS_DOMAIN_ID is {domain!r}, must be a private domain id in 0..101")
    uri = env.get("CYCLONEDDS_URI")
    if uri is not None and ('name="lo"' not in uri or "<AllowMulticast>false" not in uri):
        problems.append("CYCLONEDDS_URI does not pin Cyclone DDS to 'lo' with multicast off")
    return problems


def require_loopback(environ: dict[str, str] | None = None) -> None:
    """Raise :class:`NetworkGuardError` unless DDS is confined to loopback."""
    env = os.environ if environ is None else environ
    if env.get(ALLOW_NETWORK_VARIABLE) == "1":
        return
    problems = loopback_problems(env)
    if problems:
        raise NetworkGuardError(
            "refusing to start DDS: " + "; ".join(problems)
            + f" (set {ALLOW_NETWORK_VARIABLE}=1 only for a deliberate deployment on a real network)"
        )


def loopback_environment(domain_id: int | None = None, base: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for a child process that uses DDS on loopback only."""
    env = dict(os.environ if base is None else base)
    env.pop(ALLOW_NETWORK_VARIABLE, None)
    env.pop("ROS_STATIC_PEERS", None)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(domain_id)
    else:
        env.setdefault("ROS_DOMAIN_ID", str(DEFAULT_DOMAIN_ID))
    env["CYCLONEDDS_URI"] = CYCLONEDDS_LOOPBACK_URI
    return env
