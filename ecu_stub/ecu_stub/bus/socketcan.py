"""SocketCAN's presence, checked before a command that needs it does any work: where the kernel or
the interface is missing, CanUnavailable says what to do."""

from __future__ import annotations

import socket

from ..common.errors import CanUnavailable


def socketcan_or_explain(what_to_do: str) -> socket.socket:
    """A raw CAN socket, or CanUnavailable saying what to do where the kernel has no SocketCAN."""
    if not hasattr(socket, "AF_CAN"):
        raise CanUnavailable("this Python has no AF_CAN support")
    try:
        return socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    except OSError as e:
        raise CanUnavailable(f"this kernel has no SocketCAN ({e.strerror}). {what_to_do}") from e


def open_bus_or_explain(channel: str) -> None:
    """Fails early, in words, where the kernel or the interface is missing."""
    s = socketcan_or_explain("Run it inside the guest harness, tools/vcan_guest.sh -- COMMAND, or on a Linux "
                              f"host: 'modprobe vcan && ip link add dev {channel} type vcan && ip link set up {channel}'")
    try:
        s.bind((channel,))
    except OSError as e:
        raise CanUnavailable(f"CAN interface '{channel}': {e.strerror}; create it: 'ip link add dev {channel} "
                               f"type vcan && ip link set up {channel}'") from e
    finally:
        s.close()
