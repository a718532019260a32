"""Aircraft files for JSBSim: where they are and what the flight needs from them.

An aircraft is named (``x8``) or given as a path to its JSBSim XML file. Named
aircraft live in the package's data folder (``data/aircraft/NAME/NAME.xml`` in a source
checkout, ``share/p15035_autopilot/data/aircraft`` when installed). Beside the XML, an
``p15035.yaml`` gives the operating point and the longitudinal-hold gains.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

import yaml

PACKAGE = 'p15035_autopilot'

REQUIRED_PROPERTIES = ('fcs/left-elevon-cmd-rad', 'fcs/right-elevon-cmd-rad',
                       'fcs/left-elevon-pos-rad', 'fcs/right-elevon-pos-rad',
                       'fcs/throttle-cmd-norm')
"""Properties the flight loop writes and reads; an aircraft file must define them."""


class AircraftError(ValueError):
    """An aircraft file is missing, malformed or lacks what the flight needs."""


def _local_roots() -> list[Path]:
    here = Path(__file__).resolve()
    return [here.parents[2] / 'data', Path(sys.prefix) / 'share' / PACKAGE / 'data']


def _ament_root() -> list[Path]:
    try:  # a colcon install: the share directory of the package's own prefix
        from ament_index_python.packages import get_package_share_directory
        return [Path(get_package_share_directory(PACKAGE)) / 'data']
    except (ImportError, KeyError, LookupError, OSError, ValueError):
        return []


def data_roots() -> list[Path]:
    """Folders that may hold ``aircraft/NAME/NAME.xml`` (source checkout first)."""
    return [r for r in _local_roots() + _ament_root() if (r / 'aircraft').is_dir()]


def available() -> list[str]:
    """Names of the aircraft shipped with the package."""
    names = set()
    for root in data_roots():
        names.update(p.name for p in (root / 'aircraft').iterdir()
                     if (p / f'{p.name}.xml').is_file())
    return sorted(names)


@dataclass(frozen=True)
class OperatingPoint:
    """Cruise condition, surface limits and longitudinal-hold gains of an aircraft.

    Parameters
    ----------
    airspeed_m_s, altitude_m : float
        Trim true airspeed [m/s] and altitude above ground [m].
    elevon_limit_deg : float
        Per-surface travel limit [deg] (the actuator clip of the XML).
    elevon_rate_deg_s : float
        Per-surface rate limit [deg/s] (the actuator rate limit of the XML).
    hold : dict
        Gains of :class:`~p15035_autopilot.flight.hold.LongitudinalHold`.
    pid : dict
        ``pid`` law gains for this airframe (AutopilotConfig field names).
    envelope : dict
        ``max_roll_deg``, ``max_pitch_deg``, ``min_altitude_m``, ``max_altitude_band_m``:
        a flight leaving it stops and reports diverged.
    prior : dict
        Constants of the first-principles prior model
        (:func:`~p15035_autopilot.flight.prior.prior_model`).
    """

    airspeed_m_s: float
    altitude_m: float
    elevon_limit_deg: float
    elevon_rate_deg_s: float
    hold: dict
    pid: dict
    envelope: dict
    prior: dict


@dataclass(frozen=True)
class Aircraft:
    """A located aircraft: JSBSim root folder, model name and operating point."""

    name: str
    root: Path
    xml: Path
    operating: OperatingPoint


def _read_operating(path: Path) -> OperatingPoint:
    if not path.is_file():
        raise AircraftError(f'{path}: missing (the operating point and hold gains)')
    try:
        data = yaml.load(path.read_text(), Loader=getattr(yaml, 'CSafeLoader', yaml.SafeLoader))
    except yaml.YAMLError as exc:
        raise AircraftError(f'{path}: not valid YAML ({exc})') from None
    keys = ('airspeed_m_s', 'altitude_m', 'elevon_limit_deg', 'elevon_rate_deg_s', 'hold',
            'pid', 'envelope', 'prior')
    if not isinstance(data, dict):
        raise AircraftError(f'{path}: expected a mapping with {", ".join(keys)}')
    missing = [k for k in keys if k not in data]
    if missing:
        raise AircraftError(f'{path}: missing {", ".join(missing)}')
    for k in ('airspeed_m_s', 'altitude_m', 'elevon_limit_deg', 'elevon_rate_deg_s'):
        if not isinstance(data[k], (int, float)) or not data[k] > 0:
            raise AircraftError(f'{path}: {k} must be a number > 0, got {data[k]!r}')
    return OperatingPoint(**{k: data[k] for k in keys})


def find_aircraft(name_or_path: str) -> Aircraft:
    """Locate an aircraft by name or XML path and check that it has what the flight needs.

    Raises
    ------
    AircraftError
        The file is missing, is not JSBSim XML, or lacks a required property.
    """
    candidate = Path(name_or_path)
    if candidate.suffix == '.xml' or candidate.is_file():
        xml = candidate
        if not xml.is_file():
            raise AircraftError(f'aircraft file {xml} does not exist')
        if xml.parent.parent.name != 'aircraft' or xml.stem != xml.parent.name:
            raise AircraftError(f'{xml}: JSBSim needs the layout ROOT/aircraft/NAME/NAME.xml')
        root = xml.parent.parent.parent
    else:
        # The ament index only when the checkout and sys.prefix do not have it (importing
        # ament_index_python is a few ms of every flight).
        for root in (r for roots in (_local_roots, _ament_root) for r in roots()):
            xml = root / 'aircraft' / name_or_path / f'{name_or_path}.xml'
            if xml.is_file():
                break
        else:
            raise AircraftError(f'unknown aircraft {name_or_path!r}; choose one of '
                                f'{available()} or give ROOT/aircraft/NAME/NAME.xml')
    try:
        tree = ET.parse(xml)
    except ET.ParseError as exc:
        raise AircraftError(f'{xml}: malformed XML ({exc})') from None
    if tree.getroot().tag != 'fdm_config':
        raise AircraftError(f'{xml}: not a JSBSim aircraft (root element '
                            f'{tree.getroot().tag!r}, expected fdm_config)')
    text = xml.read_text()
    missing = [p for p in REQUIRED_PROPERTIES if p not in text]
    if missing:
        raise AircraftError(f'{xml}: lacks the properties {", ".join(missing)}')
    return Aircraft(xml.stem, root, xml, _read_operating(xml.parent / 'p15035.yaml'))
