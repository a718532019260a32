"""Console-script entry points: the stop handlers first, then the heavy imports.

Each function installs :data:`p15035_autopilot.system.stop.STOP` for SIGINT and SIGTERM
before it imports its node (rclpy, numpy, scipy: hundreds of ms), so the program
exits 0 on a signal at any point after the interpreter started.

Without an install step (the runners start their children so)::

    python -m p15035_autopilot.cli.entry controller --ros-args -p law:=mrsmc
"""

from __future__ import annotations

import sys

from ..system.stop import install, NODE_EXIT_AFTER_S

RECORDER_EXIT_AFTER_S = 2.5
"""The recorder still running this long after SIGINT/SIGTERM exits 0 at once."""


def controller() -> int:
    """Console script ``controller``."""
    install(NODE_EXIT_AFTER_S)
    # BLAS on one thread (as the p15035 command), set before numpy loads OpenBLAS: a
    # second BLAS thread only spins on a busy machine (a Kalman design on a parameter
    # change: 30 ms with the default threads, 13 ms with one, at load 10).
    import os
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
    from ..nodes.controller import main
    return main()


def plant_sim() -> int:
    """Console script ``plant_sim``."""
    install(NODE_EXIT_AFTER_S)
    from ..nodes.plant_sim import main
    return main()


def reference() -> int:
    """Console script ``reference``."""
    install(NODE_EXIT_AFTER_S)
    from ..nodes.reference import main
    return main()


def mavlink_bridge() -> int:
    """Console script ``mavlink_bridge``."""
    install(NODE_EXIT_AFTER_S)
    from ..nodes.mavlink_bridge import main
    return main()


def recorder() -> int:
    """Console script ``recorder``."""
    # Longer than the nodes: finishing the MCAP summary takes a moment; a teardown that
    # hangs still ends (its messages are on disk as they came: bag-recover).
    install(RECORDER_EXIT_AFTER_S)
    from ..nodes.recorder import main
    return main()


def live_view() -> int:
    """Console script ``live_view``."""
    install()
    from ..nodes.live_view import main
    return main()


def sim_vehicle() -> int:
    """Console script ``sim_vehicle``."""
    install(NODE_EXIT_AFTER_S)
    from .sim_vehicle import main
    return main()


def jsbsim_sim() -> int:
    """Console script ``jsbsim_sim``."""
    install()
    from ..nodes.jsbsim_sim import main
    return main()


PROGRAMS = {'controller': controller, 'plant_sim': plant_sim, 'reference': reference,
            'mavlink_bridge': mavlink_bridge, 'recorder': recorder, 'live_view': live_view,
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
