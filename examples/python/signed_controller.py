#!/usr/bin/env python3
"""An external controller for a samara rig: signed turntable commands.

The rig acts on commands from the bus only with external control on (its
rig file's [control] external = true and key_file, and `samara drive
--external-control`), and only on commands signed with the same key:
HMAC-SHA256 over the message's LCM encoding with `mac` all zero and
`receive_utime` 0, for the rig's session, with a sequence number that
only grows.

    samara key new rig.key    # once; give the controller a copy (mode 0600)
    PYTHONPATH=build/lcmtypes/python \\
        examples/python/signed_controller.py --key rig.key --rate 3.0

Needs the PyPI `lcm` package (scripts/install-deps.sh installs lcm==1.5.3)
and the project's types, made by `lcm-gen -p` at build time
(build/lcmtypes/python).
"""
import argparse
import hashlib
import hmac
import os
import secrets
import select
import stat
import sys
import time

import lcm

from samara import session_info_t, turntable_command_t

SESSION_CHANNEL = "SAMARA_SESSION"
TURNTABLE_COMMAND_CHANNEL = "SAMARA_TURNTABLE_CMD"
DEFAULT_URL = "udpm://239.255.76.67:7667?ttl=0"


def load_key(path):
    """The key file as the rig reads it: owner-only, 64 hex digits."""
    st = os.lstat(path)
    if not stat.S_ISREG(st.st_mode):
        sys.exit(f"{path}: key file is not a regular file")
    if st.st_mode & 0o077:
        sys.exit(f"{path}: key file has mode {stat.S_IMODE(st.st_mode):04o}; "
                 f"group and others must have no access to it (chmod 600 {path})")
    with open(path, "r", encoding="ascii") as f:
        text = f.read()
    if text.endswith("\n"):
        text = text[:-1]
    try:
        key = bytes.fromhex(text)
    except ValueError:
        key = b""
    if len(key) != 32 or len(text) != 64:
        sys.exit(f"{path}: malformed key file: 64 hex digits and a newline expected")
    return key


def sign(msg, key):
    """Sets msg.mac: HMAC-SHA256 over the encoding with mac zero and receive_utime 0."""
    msg.mac = bytes(32)
    msg.receive_utime = 0
    msg.mac = hmac.new(key, msg.encode(), hashlib.sha256).digest()
    return msg


def wait_for_session(lc, timeout_s, rig_name):
    """The session id of the first rig announcing itself (optionally by name)."""
    found = []

    def on_session(channel, data):
        s = session_info_t.decode(data)
        if rig_name is None or s.rig_name == rig_name:
            found.append(s)

    sub = lc.subscribe(SESSION_CHANNEL, on_session)
    deadline = time.monotonic() + timeout_s
    try:
        while not found:
            left = deadline - time.monotonic()
            if left <= 0:
                sys.exit(f"no rig session heard on {SESSION_CHANNEL} within {timeout_s} s")
            ready, _, _ = select.select([lc.fileno()], [], [], left)
            if ready:
                lc.handle()
    finally:
        lc.unsubscribe(sub)
    return found[0]


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--key", required=True, help="key file (samara key new), mode 0600")
    p.add_argument("--url", default=os.environ.get("LCM_DEFAULT_URL", DEFAULT_URL), help="LCM URL")
    p.add_argument("--rate", type=float, default=3.0, help="turntable rate to command [rad/s]")
    p.add_argument("--hz", type=float, default=50.0, help="commands per second")
    p.add_argument("--duration", type=float, default=0.0, help="stop after S seconds (0 = until Ctrl-C)")
    p.add_argument("--session-timeout", type=float, default=10.0,
                   help="how long to wait for the rig's session announcement [s]")
    p.add_argument("--rig-name", default=None, help="only this rig ([rig] name)")
    a = p.parse_args()
    if not a.hz > 0:
        sys.exit("--hz must be > 0")

    key = load_key(a.key)
    lc = lcm.LCM(a.url)
    session = wait_for_session(lc, a.session_timeout, a.rig_name)
    print(f"commanding rig '{session.rig_name}' (session {session.session_id & (2**64 - 1):016x}) "
          f"at {a.rate} rad/s, {a.hz} Hz", flush=True)

    sender_id = secrets.randbits(63)
    sequence = 0
    period = 1.0 / a.hz
    start = time.monotonic()
    next_t = start
    try:
        while a.duration <= 0 or time.monotonic() - start < a.duration:
            sequence += 1
            m = turntable_command_t()
            m.utime = int(time.time() * 1e6)
            m.rate_rad_per_s = a.rate
            m.session_id = session.session_id
            m.sender_id = sender_id
            m.sequence = sequence
            lc.publish(TURNTABLE_COMMAND_CHANNEL, sign(m, key).encode())
            next_t += period
            time.sleep(max(0.0, next_t - time.monotonic()))
    except KeyboardInterrupt:
        pass
    print(f"sent {sequence} signed commands", flush=True)


if __name__ == "__main__":
    main()
