"""rosbag2-compatible MCAP bags, written with the ``mcap`` package only.

A bag is a directory holding ``<name>_0.mcap`` and ``metadata.yaml`` exactly as
rosbag2 (Jazzy/Kilted, metadata version 9) writes them:

* MCAP profile ``ros2``; one schema per message type, encoding ``ros2msg``,
  whose data is the *complete* message definition (root ``.msg`` text, then
  every dependency once, depth first, dependencies sorted, each preceded by a
  line of 80 ``=`` and ``MSG: pkg/Type``), as rosbag2's
  LocalMessageDefinitionSource concatenates them;
* channels with message encoding ``cdr`` and channel metadata
  ``offered_qos_profiles`` (YAML) and ``topic_type_hash`` (RIHS01, taken from
  the type's installed ``.json`` type description, the value DDS announces);
* log time = receive time, publish time = send time; zstd-compressed chunks.

Crash safety: a chunk closes when it reaches ``chunk_size`` or when it is
``metadata_period_s`` old (:meth:`BagWriter.tick`), each closed chunk goes
straight to the OS, and ``metadata.yaml`` is rewritten with the counts so far
at the same period. A recorder killed with SIGKILL therefore leaves a bag whose
file lacks only its summary section and the last open chunk;
:func:`repair_bag` rewrites such a file into a complete one (readers such as
rosbags need the summary). Readers: rosbags (AnyReader, verifies the RIHS01
hashes) and ``mcap_ros2``.
"""
from __future__ import annotations

import os
import re
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.writer import CompressionType, Writer

PRIMITIVE_TYPES = {
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16",
    "int32", "uint32", "int64", "uint64", "string", "wstring",
}
# The regex rosbag2 uses to pick field types out of a .msg file.
_FIELD_TYPE = re.compile(r"(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+")

# rosbag2's "infinite" duration in QoS profiles.
_INFINITE = {"sec": 9223372036, "nsec": 854775807}


def _split_type(type_name: str) -> tuple[str, str, str]:
    parts = type_name.split("/")
    if len(parts) == 2:
        return parts[0], "msg", parts[1]
    if len(parts) == 3:
        return parts[0], parts[1], parts[2]
    raise ValueError(f"not a ROS type name: {type_name!r} (expected pkg/msg/Type)")


def _share_dirs() -> list[Path]:
    dirs = [Path(p) / "share" for p in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep) if p]
    dirs.append(Path(sys.prefix) / "share")
    return dirs


def _interface_file(type_name: str, suffix: str) -> Path:
    package, namespace, name = _split_type(type_name)
    for share in _share_dirs():
        candidate = share / package / namespace / f"{name}{suffix}"
        if candidate.is_file():
            return candidate
    raise FileNotFoundError(f"no {suffix} file for {type_name} under {[str(d) for d in _share_dirs()]}")


def full_message_definition(type_name: str) -> str:
    """The complete ``ros2msg`` definition of ``type_name`` as rosbag2 stores it."""
    seen: set[str] = set()

    def expand(current: str) -> str:
        text = _interface_file(current, ".msg").read_text()
        package = _split_type(current)[0]
        dependencies = {
            field if "/" in field else f"{package}/{field}"
            for field in _FIELD_TYPE.findall(text)
            if field not in PRIMITIVE_TYPES
        }
        out = text
        for dep in sorted(dependencies):
            if dep not in seen:
                seen.add(dep)
                out += "\n" + "=" * 80 + "\nMSG: " + dep + "\n" + expand(dep)
        return out

    return expand(type_name)


def type_hash(type_name: str) -> str:
    """RIHS01 hash of ``type_name`` from its installed type description."""
    import json

    description = json.loads(_interface_file(type_name, ".json").read_text())
    canonical = type_name if type_name.count("/") == 2 else "{0}/msg/{2}".format(*_split_type(type_name))
    for entry in description["type_hashes"]:
        if entry["type_name"] == canonical:
            return entry["hash_string"]
    raise KeyError(f"{type_name} has no type hash in its description")


def qos_profile_dict(depth: int = 10, reliable: bool = True, transient_local: bool = False) -> dict:
    """One offered QoS profile in rosbag2 metadata-v9 form."""
    return {
        "history": "keep_last",
        "depth": depth,
        "reliability": "reliable" if reliable else "best_effort",
        "durability": "transient_local" if transient_local else "volatile",
        "deadline": dict(_INFINITE),
        "lifespan": dict(_INFINITE),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(_INFINITE),
        "avoid_ros_namespace_conventions": False,
    }


@dataclass
class _Topic:
    name: str
    type_name: str
    channel_id: int
    qos: list[dict]
    type_hash: str
    count: int = 0


class BagWriter:
    """Write a rosbag2 (MCAP, metadata v9) bag directory.

    >>> w = BagWriter("bags/run1"); w.add_topic("/vehicle/state", "ps_guidance_msgs/msg/VehicleState")
    >>> w.write("/vehicle/state", cdr_bytes, log_time_ns=t)  # doctest: +SKIP
    >>> w.close()
    """

    def __init__(self, path: str | os.PathLike, chunk_size: int = 64 * 1024, metadata_period_s: float = 1.0,
                 ros_distro: str = "kilted"):
        self.path = Path(path)
        if self.path.exists() and any(self.path.iterdir()):
            raise FileExistsError(f"bag directory {self.path} exists and is not empty")
        self.path.mkdir(parents=True, exist_ok=True)
        self.file_name = f"{self.path.name}_0.mcap"
        # Buffered on purpose: mcap wraps a raw (unbuffered) stream in a BufferedWriter of
        # its own that our close() would not flush. tick() flushes through mcap instead.
        self._stream = open(self.path / self.file_name, "wb")
        self._writer = Writer(self._stream, chunk_size=chunk_size, compression=CompressionType.ZSTD)
        self._writer.start(profile="ros2", library="ps_guidance-bag-writer")
        self._schemas: dict[str, int] = {}
        self._topics: dict[str, _Topic] = {}
        self._first_ns: int | None = None
        self._last_ns: int | None = None
        self._sequence = 0
        self._metadata_period_s = metadata_period_s
        self._last_metadata_write = 0.0
        self._ros_distro = ros_distro
        self.closed = False
        self._write_metadata()

    # -- topics ---------------------------------------------------------------
    def add_topic(self, topic: str, type_name: str, qos: list[dict] | None = None) -> None:
        if topic in self._topics:
            return
        if type_name.count("/") == 1:
            type_name = "{0}/msg/{2}".format(*_split_type(type_name))
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding="ros2msg", data=full_message_definition(type_name).encode()
            )
        qos = qos if qos is not None else [qos_profile_dict()]
        rihs = type_hash(type_name)
        channel_id = self._writer.register_channel(
            topic=topic, message_encoding="cdr", schema_id=self._schemas[type_name],
            metadata={"offered_qos_profiles": yaml.safe_dump(qos, sort_keys=False).strip(),
                      "topic_type_hash": rihs},
        )
        self._topics[topic] = _Topic(topic, type_name, channel_id, qos, rihs)
        self._write_metadata()

    @property
    def topics(self) -> dict[str, str]:
        return {t.name: t.type_name for t in self._topics.values()}

    # -- messages -------------------------------------------------------------
    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None) -> None:
        """Append one CDR-serialised message (with its 4-byte encapsulation header)."""
        entry = self._topics[topic]
        self._sequence += 1
        self._writer.add_message(
            channel_id=entry.channel_id, log_time=log_time_ns,
            publish_time=log_time_ns if publish_time_ns is None else publish_time_ns,
            data=bytes(data), sequence=self._sequence,
        )
        entry.count += 1
        self._first_ns = log_time_ns if self._first_ns is None else min(self._first_ns, log_time_ns)
        self._last_ns = log_time_ns if self._last_ns is None else max(self._last_ns, log_time_ns)
        self.tick()

    def tick(self) -> None:
        """Close the open chunk and rewrite metadata.yaml once per ``metadata_period_s``.

        Called after every message and periodically by the recorder while idle, so
        everything older than one period is on disk: SIGKILL loses at most that.
        """
        if time.monotonic() - self._last_metadata_write >= self._metadata_period_s:
            if self._first_ns is not None:
                self._writer.flush()        # finalises the open chunk (no-op when empty)
            self._write_metadata()

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self._topics.values())

    # -- metadata -------------------------------------------------------------
    def _info(self) -> dict:
        start = self._first_ns or 0
        duration = (self._last_ns - self._first_ns) if self._first_ns is not None else 0
        return {
            "version": 9,
            "storage_identifier": "mcap",
            "duration": {"nanoseconds": duration},
            "starting_time": {"nanoseconds_since_epoch": start},
            "message_count": self.message_count,
            "topics_with_message_count": [
                {"topic_metadata": {"name": t.name, "type": t.type_name, "serialization_format": "cdr",
                                    "offered_qos_profiles": t.qos, "type_description_hash": t.type_hash},
                 "message_count": t.count}
                for t in self._topics.values()
            ],
            "compression_format": "",
            "compression_mode": "",
            "relative_file_paths": [self.file_name],
            "files": [{"path": self.file_name, "starting_time": {"nanoseconds_since_epoch": start},
                       "duration": {"nanoseconds": duration}, "message_count": self.message_count}],
            "custom_data": {},
            "ros_distro": self._ros_distro,
        }

    def _write_metadata(self) -> None:
        tmp = self.path / "metadata.yaml.tmp"
        tmp.write_text(yaml.safe_dump({"rosbag2_bagfile_information": self._info()}, sort_keys=False))
        os.replace(tmp, self.path / "metadata.yaml")  # atomic: a crash never leaves half a file
        self._last_metadata_write = time.monotonic()

    def close(self) -> None:
        if self.closed:
            return
        self._writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(self._info(), sort_keys=False)})
        self._writer.finish()
        self._stream.close()
        self._write_metadata()
        self.closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def bag_is_complete(path: str | os.PathLike) -> bool:
    """True when the bag's MCAP file ends with a footer (it was closed)."""
    path = Path(path)
    files = sorted(path.glob("*.mcap"))
    if not files:
        return False
    data = files[0].read_bytes()
    return len(data) >= 8 and data[-8:] == b"\x89MCAP0\r\n" and len(data) > 16


def repair_bag(path: str | os.PathLike) -> int:
    """Rewrite a bag whose recorder died (no MCAP summary) into a complete one.

    Reads every intact record of the truncated file in order, stops at the
    first damaged or missing byte (the chunk being written when the process
    died), and writes a new file with the same schemas, channels and messages,
    plus a summary and an up-to-date ``metadata.yaml``. Returns the number of
    messages kept. A complete bag is left untouched.
    """
    from mcap.records import Channel, Message, Schema
    from mcap.stream_reader import StreamReader

    path = Path(path)
    if bag_is_complete(path):
        return -1
    meta = yaml.safe_load((path / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    source = path / meta["relative_file_paths"][0]
    qos_by_topic = {t["topic_metadata"]["name"]: t["topic_metadata"].get("offered_qos_profiles")
                    for t in meta["topics_with_message_count"]}
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    messages: list[Message] = []
    with open(source, "rb") as stream:
        try:
            for record in StreamReader(stream, skip_magic=False).records:
                if isinstance(record, Schema):
                    schemas[record.id] = record
                elif isinstance(record, Channel):
                    channels[record.id] = record
                elif isinstance(record, Message):
                    messages.append(record)
        except Exception:  # noqa: BLE001 - truncated/corrupt tail: keep what was intact
            pass
    damaged = source.with_suffix(".mcap.damaged")
    os.replace(source, damaged)
    with open(source, "wb") as out:
        writer = Writer(out, compression=CompressionType.ZSTD)
        writer.start(profile="ros2", library="ps_guidance-bag-repair")
        schema_ids = {sid: writer.register_schema(s.name, s.encoding, s.data) for sid, s in schemas.items()}
        channel_ids = {cid: writer.register_channel(c.topic, c.message_encoding, schema_ids[c.schema_id], c.metadata)
                       for cid, c in channels.items() if c.schema_id in schema_ids}
        counts: dict[str, int] = {}
        first = last = None
        for m in messages:
            if m.channel_id not in channel_ids:
                continue
            writer.add_message(channel_ids[m.channel_id], m.log_time, m.data, m.publish_time, m.sequence)
            topic = channels[m.channel_id].topic
            counts[topic] = counts.get(topic, 0) + 1
            first = m.log_time if first is None else min(first, m.log_time)
            last = m.log_time if last is None else max(last, m.log_time)
        for t in meta["topics_with_message_count"]:
            t["message_count"] = counts.get(t["topic_metadata"]["name"], 0)
            if qos_by_topic.get(t["topic_metadata"]["name"]) is None:
                t["topic_metadata"].pop("offered_qos_profiles", None)
        total = sum(counts.values())
        meta["message_count"] = total
        meta["starting_time"] = {"nanoseconds_since_epoch": first or 0}
        meta["duration"] = {"nanoseconds": (last - first) if first is not None else 0}
        meta["files"] = [{"path": source.name, "starting_time": meta["starting_time"],
                          "duration": meta["duration"], "message_count": total}]
        writer.add_metadata("rosbag2", {"serialized_metadata": yaml.safe_dump(meta, sort_keys=False)})
        writer.finish()
    damaged.unlink()
    (path / "metadata.yaml").write_text(yaml.safe_dump({"rosbag2_bagfile_information": meta}, sort_keys=False))
    return total
