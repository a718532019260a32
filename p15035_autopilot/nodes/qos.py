"""QoS profiles shared by the nodes.

``LOOP_WRITER``: the writers of the loop's per-step topics (imu, /clock, the
references, elevons and the controller's per-step outputs). Reliable with a deep
history: a reliable KEEP_LAST writer drops a sample from its history once ``depth``
newer ones were written, acknowledged or not, so a reader that falls behind by more
than ``depth`` samples loses them. At 10 a recorder stalled for 25 ms (a loaded
2-core machine, an MCAP chunk being compressed) lost 17 Imu samples of a lockstep run
at 400 steps/s; 1000 samples are 2.5 s of slack at that rate (a few hundred kB per
writer, allocated only as the history fills).
"""

from rclpy.qos import QoSProfile, ReliabilityPolicy

LOOP_WRITER_DEPTH = 1000
LOOP_WRITER = QoSProfile(depth=LOOP_WRITER_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
