"""Independent DDS client (Cyclone DDS, not rclpy/Fast DDS) that reads GuidanceCommand off the wire.

The IDL types below re-declare ps_guidance_msgs/GuidanceCommand field by field
as ROS 2 maps it to DDS (type name <pkg>::msg::dds_::<Type>_, topic rt/<name>).
Prints one JSON line per sample; stops after --count samples that are not WAITING
(start-up heartbeats) or after --timeout s.
Cyclone is pinned to the loopback interface with multicast off (CYCLONEDDS_URI).
(No "from __future__ import annotations": cyclonedds resolves the real type hints.)
"""

import argparse
import json
import os
import sys
import time
from dataclasses import dataclass

from cyclonedds.core import Policy, Qos
from cyclonedds.domain import DomainParticipant
from cyclonedds.idl import IdlStruct
from cyclonedds.idl.types import float64, int32, sequence, uint8, uint32, uint64
from cyclonedds.sub import DataReader, InvalidSample
from cyclonedds.topic import Topic
from cyclonedds.util import duration


@dataclass
class Time(IdlStruct, typename="builtin_interfaces::msg::dds_::Time_"):
    sec: int32 = 0
    nanosec: uint32 = 0


@dataclass
class Header(IdlStruct, typename="std_msgs::msg::dds_::Header_"):
    stamp: Time = None
    frame_id: str = ""


@dataclass
class Vector3(IdlStruct, typename="geometry_msgs::msg::dds_::Vector3_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0


@dataclass
class Quaternion(IdlStruct, typename="geometry_msgs::msg::dds_::Quaternion_"):
    x: float64 = 0.0
    y: float64 = 0.0
    z: float64 = 0.0
    w: float64 = 1.0


@dataclass
class GuidanceCommand(IdlStruct, typename="ps_guidance_msgs::msg::dds_::GuidanceCommand_"):
    header: Header = None
    status: uint8 = 0
    status_reason: str = ""
    thrust: float64 = 0.0
    thrust_direction: Vector3 = None
    thrust_vector: Vector3 = None
    attitude: Quaternion = None
    plan_id: uint64 = 0
    plan_age: float64 = 0.0
    state_sequence: uint64 = 0
    state_age: float64 = 0.0
    phase_index: uint8 = 0
    control_names: sequence[str] = None
    control_values: sequence[float64] = None
    cutoff_time: float64 = 0.0


def main() -> int:
    parser = argparse.ArgumentParser()
    parser.add_argument("--count", type=int, default=50)
    parser.add_argument("--timeout", type=float, default=30.0)
    args = parser.parse_args()
    uri = os.environ.get("CYCLONEDDS_URI", "")
    if 'name="lo"' not in uri or "<AllowMulticast>false" not in uri:
        print("refusing: CYCLONEDDS_URI must pin Cyclone DDS to lo without multicast", file=sys.stderr)
        return 2
    participant = DomainParticipant(int(os.environ["ROS_DOMAIN_ID"]))
    qos = Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.Volatile,
              Policy.History.KeepLast(100))
    reader = DataReader(participant, Topic(participant, "rt/guidance/command", GuidanceCommand, qos=qos), qos=qos)
    print("CYCLONE_READY", flush=True)
    received, flying, deadline = 0, 0, time.monotonic() + args.timeout
    while flying < args.count and time.monotonic() < deadline:
        for sample in reader.take(N=100):
            if isinstance(sample, InvalidSample):
                continue
            received += 1
            flying += int(sample.status != 7)          # 7 = STATUS_WAITING
            print(json.dumps({
                "status": int(sample.status), "thrust": sample.thrust, "frame_id": sample.header.frame_id,
                "direction": [sample.thrust_direction.x, sample.thrust_direction.y, sample.thrust_direction.z],
                "vector": [sample.thrust_vector.x, sample.thrust_vector.y, sample.thrust_vector.z],
                "attitude": [sample.attitude.x, sample.attitude.y, sample.attitude.z, sample.attitude.w],
                "state_sequence": int(sample.state_sequence), "reason": sample.status_reason,
                "controls": dict(zip(sample.control_names or [], sample.control_values or [])),
            }), flush=True)
        time.sleep(0.01)
    print(f"CYCLONE_DONE {received}", flush=True)
    return 0 if received else 1


if __name__ == "__main__":
    sys.exit(main())
