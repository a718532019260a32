"""Console-script entry points: the stop handlers first, then the heavy imports.

Each function installs :data:`p15035_autopilot.stop.STOP` for SIGINT and SIGTERM
before it imports its node (rclpy, numpy, scipy: hundreds of ms), so the program
exits 0 on a signal at any point after the interpreter started.
"""

from __future__ import annotations

from .stop import install


def controller() -> int:
    """Console script ``controller``."""
    install()
    from .nodes.controller import main
    return main()


def plant_sim() -> int:
    """Console script ``plant_sim``."""
    install()
    from .nodes.plant_sim import main
    return main()


def reference() -> int:
    """Console script ``reference``."""
    install()
    from .nodes.reference import main
    return main()


def mavlink_bridge() -> int:
    """Console script ``mavlink_bridge``."""
    install()
    from .nodes.mavlink_bridge import main
    return main()


def sim_vehicle() -> int:
    """Console script ``sim_vehicle``."""
    install()
    from .mavlink.sim_vehicle import main
    return main()
