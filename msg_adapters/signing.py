"""MAVLink 2 signing on a pymavlink connection, with per-cause rejection counts.

pymavlink checks signatures in ``MAVLink.check_signature``; it records a stream's
timestamp before it checks the HMAC, so a forged frame with a far-future timestamp
would make every later genuine frame look like a replay. :class:`SigningGuard`
checks the HMAC first and only then lets pymavlink apply its timestamp rules, and
counts unsigned, badly signed and replayed frames separately. The key is kept
inside the pymavlink object and never formatted into any message.
"""

from __future__ import annotations

from dataclasses import dataclass
import hashlib
import hmac


@dataclass
class SigningCounters:
    """Incoming frames by signature outcome."""

    accepted: int = 0
    unsigned_rejected: int = 0
    bad_signature: int = 0
    replayed: int = 0


class SigningGuard:
    """Signs outgoing frames and rejects unsigned, wrongly signed and replayed ones.

    Parameters
    ----------
    conn : pymavlink.mavutil.mavfile
        The connection to protect.
    key : bytes
        32-byte secret key.
    link_id : int
        Signing link id of our outgoing frames (0..255).
    """

    def __init__(self, conn, key: bytes, link_id: int = 0) -> None:
        if len(key) != 32:
            raise ValueError('a MAVLink signing key has 32 bytes')
        self.counters = SigningCounters()
        conn.setup_signing(key, sign_outgoing=True,
                           allow_unsigned_callback=self._reject_unsigned, link_id=link_id)
        mav = conn.mav
        self._key_check = _HmacCheck(key)
        self._original = mav.check_signature
        mav.check_signature = self._check_signature

    def _reject_unsigned(self, mav, msg_id: int) -> bool:
        # Called by pymavlink for unsigned frames and, after a failed check, for
        # signed ones; only the unsigned ones are counted here.
        if not self._last_was_signed:
            self.counters.unsigned_rejected += 1
        self._last_was_signed = False
        return False

    _last_was_signed = False

    def _check_signature(self, msgbuf, src_system: int, src_component: int) -> bool:
        self._last_was_signed = True
        if not self._key_check(msgbuf):
            self.counters.bad_signature += 1
            return False
        if not self._original(msgbuf, src_system, src_component):
            self.counters.replayed += 1
            return False
        self._last_was_signed = False
        self.counters.accepted += 1
        return True


class _HmacCheck:
    """Constant-time check of the 6-byte signature (SHA-256 over key + frame)."""

    def __init__(self, key: bytes) -> None:
        self.__key = bytes(key)

    def __repr__(self) -> str:
        return '<_HmacCheck key=***>'

    def __call__(self, msgbuf) -> bool:
        buf = bytes(msgbuf)
        digest = hashlib.sha256(self.__key + buf[:-6]).digest()[:6]
        return hmac.compare_digest(digest, buf[-6:])
