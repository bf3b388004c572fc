#!/usr/bin/env python3
"""Another host on the rig's LAN: unsigned commands at 100 Hz until SIGTERM.

turntable_command_t at -30 rad/s, every other one stamped one hour ahead,
and supply_command_t switching the output on. Prints how many it sent.
"""
import argparse
import signal
import sys
import time

import lcm

from samara import supply_command_t, turntable_command_t

p = argparse.ArgumentParser()
p.add_argument("--url", required=True)
p.add_argument("--hz", type=float, default=100.0)
a = p.parse_args()

running = True


def stop(signum, frame):
    global running
    running = False


signal.signal(signal.SIGTERM, stop)
signal.signal(signal.SIGINT, stop)
lc = lcm.LCM(a.url)
sent = 0
next_t = time.monotonic()
while running:
    now = int(time.time() * 1e6)
    t = turntable_command_t()
    t.utime = now + (3600 * 1000000 if sent % 2 == 0 else 0)
    t.rate_rad_per_s = -30.0
    t.mac = bytes(32)
    lc.publish("SAMARA_TURNTABLE_CMD", t.encode())
    s = supply_command_t()
    s.utime = now
    s.channel = 1
    s.voltage_V = 2.0
    s.current_limit_A = 1.0
    s.output_on = True
    s.mac = bytes(32)
    lc.publish("SAMARA_SUPPLY_CMD", s.encode())
    sent += 1
    next_t += 1.0 / a.hz
    time.sleep(max(0.0, next_t - time.monotonic()))
print(f"intruder sent {sent} turntable commands", flush=True)
sys.exit(0)
