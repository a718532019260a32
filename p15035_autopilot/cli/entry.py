"""Console-script entry points: the stop handlers first, then the heavy imports.

Each function installs :data:`p15035_autopilot.system.stop.STOP` for SIGINT and SIGTERM
before it imports its node (rclpy, numpy, scipy: hundreds of ms), so the program
exits 0 on a signal at any point after the interpreter started: at once during the
imports (``starting``: nothing to tear down yet), in order once the node has begun.

Without an install step (the runners start their children so)::

    python -m p15035_autopilot.cli.entry controller --ros-args -p law:=mrsmc
"""

from __future__ import annotations

import os
import sys

from ..system.stop import install, NODE_EXIT_AFTER_S

RECORDER_EXIT_AFTER_S = 2.5
"""The recorder still running this long after SIGINT/SIGTERM exits 0 at once."""


def refused(status: int) -> int:
    """Return ``status``; after a refusal (non-zero) end the process at once instead.

    A node that refused its configuration has printed its one line, destroyed its node
    and shut rclpy down; what is left is the interpreter's finalization (the DDS
    participant factory, numpy's and scipy's modules): 0.4-0.9 s on a loaded machine
    between the line and the exit, which a launch waits for before it stops the rest.
    """
    if status:
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (AttributeError, OSError, ValueError):  # closed or no stream
                pass
        os._exit(status)
    return status


def controller() -> int:
    """Console script ``controller``.

    An unknown ``law`` on the command line is refused before rclpy, numpy and scipy are
    imported (:mod:`p15035_autopilot.params.preflight`: one line, exit 1, in about
    0.3 s instead of seconds); every other check is the node's.
    """
    install(NODE_EXIT_AFTER_S, starting=True)
    from ..params.preflight import law_refusal
    reason = law_refusal(sys.argv[1:])
    if reason:
        print(f'controller: {reason}', file=sys.stderr)
        return 1
    # BLAS on one thread (as the p15035 command), set before numpy loads OpenBLAS: a
    # second BLAS thread only spins on a busy machine (a Kalman design on a parameter
    # change: 30 ms with the default threads, 13 ms with one, at load 10).
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
    from ..nodes.controller import main
    return refused(main())


def plant_sim() -> int:
    """Console script ``plant_sim``."""
    install(NODE_EXIT_AFTER_S, starting=True)
    from ..nodes.plant_sim import main
    return refused(main())


def reference() -> int:
    """Console script ``reference``."""
    install(NODE_EXIT_AFTER_S, starting=True)
    from ..nodes.reference import main
    return refused(main())


def mavlink_bridge() -> int:
    """Console script ``mavlink_bridge``."""
    install(NODE_EXIT_AFTER_S, starting=True)
    from ..nodes.mavlink_bridge import main
    return refused(main())


def px4_bridge() -> int:
    """Console script ``px4_bridge``."""
    install(NODE_EXIT_AFTER_S, starting=True)
    from ..nodes.px4_bridge import main
    return refused(main())


def recorder() -> int:
    """Console script ``recorder``."""
    # Longer than the nodes: finishing the MCAP summary takes a moment; a teardown that
    # hangs still ends (its messages are on disk as they came: bag-recover).
    install(RECORDER_EXIT_AFTER_S, starting=True)
    from ..nodes.recorder import main
    return refused(main())


def live_view() -> int:
    """Console script ``live_view``."""
    install(starting=True)
    from ..nodes.live_view import main
    return refused(main())


def sim_vehicle() -> int:
    """Console script ``sim_vehicle``."""
    install(NODE_EXIT_AFTER_S)
    from .sim_vehicle import main
    return main()


def jsbsim_sim() -> int:
    """Console script ``jsbsim_sim``."""
    install(starting=True)
    from ..nodes.jsbsim_sim import main
    return refused(main())


PROGRAMS = {'controller': controller, 'plant_sim': plant_sim, 'reference': reference,
            'mavlink_bridge': mavlink_bridge, 'px4_bridge': px4_bridge, 'recorder': recorder,
            'live_view': live_view,
            'sim_vehicle': sim_vehicle, 'jsbsim_sim': jsbsim_sim}


def main(argv: list[str] | None = None) -> int:
    """Run ``argv[1]`` (one of PROGRAMS) with the arguments after it."""
    argv = sys.argv if argv is None else argv
    if len(argv) < 2 or argv[1] not in PROGRAMS:
        print(f'usage: python -m p15035_autopilot.cli.entry {{{",".join(PROGRAMS)}}} [ARGS...]',
              file=sys.stderr)
        return 2
    name = argv.pop(1)  # the program parses the arguments after its name
    return PROGRAMS[name]()


if __name__ == '__main__':
    install(NODE_EXIT_AFTER_S)
    sys.exit(main())
