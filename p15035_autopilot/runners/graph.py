"""Is the runner alone on its domain? Foreign publishers on the loop topics (rclpy).

A run shares its ROS domain with whatever else is there: an orphan of an earlier run
(killed with SIGKILL before parent-death signals existed, or started by hand) keeps
publishing /clock and /imu, and the next run's lockstep then mixes two plants without
a word (319 of 400 imu, a 15.8 deg lockstep difference, seen). So before step 0 each
runner counts the publishers on the topics its own children publish, with its own node
(matching is checked already, so discovery has had its time), and refuses the run in
one line when there are more than its own.
"""

from __future__ import annotations

from typing import Mapping, Sequence


SHARED_TOPICS = frozenset({'/diagnostics', '/rosout', '/parameter_events'})
"""Topics every node may publish on: not checked."""


class ForeignPublisher(ValueError):
    """Another process publishes on a topic of this run (the message names topic and node)."""


def foreign_publishers(node, published_by: Mapping[str, Sequence[str]]) -> list[str]:
    """Describe each topic with more publishers than this run's own (empty: alone).

    Parameters
    ----------
    node : rclpy.node.Node
        Any node of the runner on the run's domain.
    published_by : mapping
        Child name -> the topics it publishes (one publisher each).
    """
    expected: dict[str, int] = {}
    for topics in published_by.values():
        for topic in topics:
            if topic not in SHARED_TOPICS:
                expected[topic] = expected.get(topic, 0) + 1
    found = []
    for topic, count in expected.items():
        infos = node.get_publishers_info_by_topic(topic)
        if len(infos) > count:
            names = sorted({f'{i.node_namespace.rstrip("/")}/{i.node_name}' for i in infos})
            found.append(f'{topic} has {len(infos)} publishers ({count} expected; nodes '
                         f'{", ".join(names)})')
    return found


def refusal(found: Sequence[str], domain_id: int) -> ForeignPublisher:
    """Return the one-line refusal of a run for what :func:`foreign_publishers` found."""
    more = f' (and {len(found) - 1} more topics)' if len(found) > 1 else ''
    return ForeignPublisher(
        f'refused: another process publishes on ROS_DOMAIN_ID {domain_id}: {found[0]}{more}; '
        'stop it (an orphan of an earlier run?) or choose another --domain-id')
