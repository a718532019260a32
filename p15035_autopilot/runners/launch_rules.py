"""What the launch files decide, without ``launch``: argument conflicts, exits, law help.

The launch files (``launch/*.launch.py``) call these so that the decisions are tested
here, where ``launch`` and ``launch_ros`` are not installed (they are not on the
package index as wheels).
"""

from __future__ import annotations

from typing import Sequence

from ..params.preflight import LAW_NAMES, law_refusal

ESSENTIAL = ('controller', 'plant_sim', 'jsbsim_sim', 'mavlink_bridge')
"""Nodes without which a launch makes no sense: when one exits, the launch ends."""


def truthy(text: str) -> bool:
    """Launch-argument boolean: true, 1, yes, on (any case); else False."""
    return str(text).strip().lower() in ('true', '1', 'yes', 'on')


def law_help() -> str:
    """Help of the ``law`` argument: every law of the registry.

    The registry's names as :data:`~p15035_autopilot.params.preflight.LAW_NAMES` writes
    them (kept equal by a test): loading a launch file imports no law, no scipy.
    """
    return 'controller law: ' + ', '.join(LAW_NAMES)


def law_conflict(law: str, params_files: Sequence[str] = (), namespace: str = '') -> str:
    """Return the controller's own refusal line for launch argument ``law`` (or '').

    The controller's parameters are ``params_files``, then the argument as launch_ros
    gives it (a last ``/**`` section); :func:`~p15035_autopilot.params.preflight.law_refusal`
    says whether the controller would certainly refuse the law they resolve to.
    """
    ros_args = ['--ros-args']
    if namespace:
        ros_args += ['-r', f'__ns:=/{namespace.strip("/")}']
    for path in params_files:
        ros_args += ['--params-file', str(path)]
    reason = law_refusal(ros_args + ['-p', f'law:={law}'])
    return f'controller: {reason}' if reason else ''


def argument_conflict(args: dict[str, str], params_files: Sequence[str] = ()) -> str:
    """Why a set of closed-loop launch arguments cannot run ('' if it can).

    Checked before any node starts: each refusal names the arguments and the fix. The
    controller's law (its ``params_files``, then the ``law`` argument as launch_ros
    gives it: a last ``/**`` section) is refused with the controller's own line when
    :func:`~p15035_autopilot.params.preflight.law_refusal` is certain the controller
    would refuse it; any other check of the law is the controller's.
    """
    if 'law' in args:
        refused = law_conflict(args['law'], params_files, args.get('namespace', ''))
        if refused:
            return refused
    lockstep = truthy(args.get('lockstep', 'true'))
    sim_time = truthy(args.get('use_sim_time', args.get('lockstep', 'true')))
    if lockstep and not sim_time:
        return ('lockstep:=true needs use_sim_time:=true (plant_sim drives /clock; on the '
                'wall clock every imu would be dropped as stale): drop use_sim_time:=false '
                'or set lockstep:=false')
    if not lockstep and sim_time:
        return ('use_sim_time:=true with lockstep:=false: nothing publishes /clock and the '
                'nodes would wait for ever; set lockstep:=true or use_sim_time:=false')
    steps = args.get('max_steps', '0')
    try:
        max_steps = int(steps)
    except ValueError:
        return f'max_steps:={steps} is not an integer'
    if max_steps < 0:
        return f'max_steps:={steps} must be >= 0'
    return ''


def exit_verdict(name: str, returncode: int | None, last_line: str = '', *,
                 finished_ok: bool = False) -> tuple[str, bool]:
    """Shutdown reason when node ``name`` exited, and whether the launch failed.

    Parameters
    ----------
    name : str
        The node's executable.
    returncode : int or None
        Its exit status (negative: killed by that signal).
    last_line : str
        The last line it wrote on stderr (its reason, for a refused configuration).
    finished_ok : bool
        An exit 0 is the expected end (plant_sim after its lockstep steps).

    Returns
    -------
    (str, bool)
        One-line reason for launch's Shutdown event; True when the exit is a failure
        (the launch must then end non-zero).
    """
    if returncode == 0:
        return (f'{name} finished' if finished_ok else f'{name} exited (status 0)'), False
    status = (f'killed by signal {-returncode}' if returncode is not None and returncode < 0
              else f'exit status {returncode}')
    reason = f'{name} exited ({status})'
    if last_line.strip():
        reason += f': {last_line.strip()}'
    return reason, True
