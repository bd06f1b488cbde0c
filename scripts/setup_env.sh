#!/usr/bin/env bash
# Set up (or bring up to date) the project's virtual environment:
#   1. create .venv with python3.11 (or $PS_GUIDANCE_PYTHON),
#   2. install the pinned packages (requirements.txt + constraints.txt),
#   3. install the loopback-only DDS guard (.pth) into the venv,
#   4. build the ROS 2 interface package in msgs/ with rosidl from the wheels and
#      install it into the venv,
#   5. install this project (editable) with its ament index markers.
# Every step is skipped when its inputs have not changed since the last run, so
# a second run takes a second or two. Safe to run any number of times.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${PS_GUIDANCE_VENV:-$ROOT/.venv}"
BUILD="$ROOT/build"
STAMPS="$VENV/.ps_guidance_stamps"
PY_BOOT="${PS_GUIDANCE_PYTHON:-}"

log() { printf '[setup %s] %s\n' "$(date +%H:%M:%S)" "$*" >&2; }   # stderr: stdout stays the job's (demo --json)
# This machine's pip configuration names local package folders that may not
# exist; pip warns about each on every call. Drop only those lines.
quiet_pip() { "$PY" -m pip "$@" 2>&1 | { grep -v 'is ignored: it is neither a file nor a directory' || true; }; }

hash_of() {  # content hash of the given files/directories (sorted, stable)
  (cd "$ROOT" && find "$@" -type f ! -name '*.pyc' ! -path '*/__pycache__/*' -print0 | sort -z |
     xargs -0 sha256sum) | sha256sum | cut -d' ' -f1
}

up_to_date() { [ -f "$STAMPS/$1" ] && [ "$(cat "$STAMPS/$1")" = "$2" ]; }
mark_done()  { mkdir -p "$STAMPS"; printf '%s' "$2" > "$STAMPS/$1"; }

# 1. virtual environment ------------------------------------------------------
if [ ! -x "$VENV/bin/python" ]; then
  if [ -z "$PY_BOOT" ]; then
    for candidate in python3.11 python3; do
      if command -v "$candidate" >/dev/null 2>&1 &&
         "$candidate" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
        PY_BOOT="$candidate"; break
      fi
    done
  fi
  if [ -z "$PY_BOOT" ]; then
    echo "error: CPython 3.11 is required (the ROS 2 wheels are cp311); set PS_GUIDANCE_PYTHON" >&2
    exit 1
  fi
  log "creating virtual environment $VENV with $PY_BOOT"
  "$PY_BOOT" -m venv "$VENV"
fi
PY="$VENV/bin/python"
SITE="$("$PY" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"

# 2. pinned packages -----------------------------------------------------------
h_req="$(hash_of requirements.txt constraints.txt)"
if ! up_to_date requirements "$h_req"; then
  log "installing pinned packages (first run: about 1-3 minutes)"
  quiet_pip install --quiet --disable-pip-version-check \
      -r "$ROOT/requirements.txt" -c "$ROOT/constraints.txt"
  mark_done requirements "$h_req"
fi

# 3. loopback guard ------------------------------------------------------------
# Runs at every interpreter start in this venv (before the ROS wheels'
# bootstrapper re-execs the interpreter, so children inherit it): DDS discovery
# defaults to this machine only, on a private domain, and Cyclone DDS (used by
# tests as an independent peer) to the loopback interface without multicast.
GUARD_SRC="$ROOT/scripts/ps_guidance_dds_guard.pth"
if ! cmp -s "$GUARD_SRC" "$SITE/00_ps_guidance_dds_guard.pth"; then
  log "installing loopback DDS guard into the venv"
  cp "$GUARD_SRC" "$SITE/00_ps_guidance_dds_guard.pth"
fi

# 4. interface package (msgs/) ------------------------------------------------
h_msgs="$(hash_of msgs)-$(cat "$STAMPS/requirements" 2>/dev/null || true)"
if ! up_to_date msgs "$h_msgs" || ! "$PY" -c 'import ps_guidance_msgs.msg' >/dev/null 2>&1; then
  log "building the ROS 2 interface package msgs/ (ps_guidance_msgs) with rosidl, about 1 minute"
  rm -rf "$BUILD/msgs"; mkdir -p "$BUILD"
  # The ament index (which rosidl asks for the available type supports) is read
  # from AMENT_PREFIX_PATH at configure time; the wheels install it in the venv.
  AMENT_PREFIX_PATH="$VENV" cmake -S "$ROOT/msgs" -B "$BUILD/msgs" \
      -DCMAKE_INSTALL_PREFIX="$VENV" -DPython3_EXECUTABLE="$PY" \
      -DBUILD_TESTING=OFF -DCMAKE_BUILD_TYPE=Release > "$BUILD/msgs.configure.log" 2>&1 ||
      { tail -40 "$BUILD/msgs.configure.log"; exit 1; }
  AMENT_PREFIX_PATH="$VENV" cmake --build "$BUILD/msgs" -j"$(nproc)" > "$BUILD/msgs.build.log" 2>&1 ||
      { tail -40 "$BUILD/msgs.build.log"; exit 1; }
  cmake --install "$BUILD/msgs" > "$BUILD/msgs.install.log" 2>&1 ||
      { tail -40 "$BUILD/msgs.install.log"; exit 1; }
  "$PY" -c 'from ps_guidance_msgs.msg import VehicleState, GuidanceCommand, GuidancePlan' 
  mark_done msgs "$h_msgs"
fi

# 5. this project ---------------------------------------------------------------
h_proj="$(hash_of pyproject.toml ament)"
if ! up_to_date project "$h_proj" || ! "$PY" -c 'import ps_guidance, sim_node' >/dev/null 2>&1; then
  log "installing ps_guidance and sim_node (editable) with their ament index entries"
  quiet_pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e "$ROOT"
  "$PY" "$ROOT/scripts/install_ament_layout.py" "$VENV"
  mark_done project "$h_proj"
fi
