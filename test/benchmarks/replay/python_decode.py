"""The Python reference of issue 6's replay target: an lcm.EventLog loop
that only decodes the load-cell messages (lcm-gen Python types) of the same
logs samara replays. Prints one line: events, decoded, seconds.

    python python_decode.py GEN_DIR LOG...
"""
import sys
import time

sys.path.insert(0, sys.argv[1])
import lcm  # noqa: E402
from samara import force_torque_t  # noqa: E402

start = time.perf_counter()
events = decoded = 0
for path in sys.argv[2:]:
    for event in lcm.EventLog(path, "r"):
        events += 1
        if event.channel == "SAMARA_FT":
            force_torque_t.decode(event.data)
            decoded += 1
print(f"{events} {decoded} {time.perf_counter() - start:.3f}")
