"""Which TCP addresses a process and its descendants listen on (Linux ``/proc``).

The check that a local Ray cluster (:func:`graspqp.dataset.engines.ray_engine.start_local_cluster`)
stays on loopback, used by its test and by ``benchmarks/dataset.py``; the same as reading
``ss -tlnp`` for those pids. A listening socket is a line of ``/proc/net/tcp`` or
``/proc/net/tcp6`` in state ``0A`` (LISTEN); it belongs to the processes holding its inode
among their file descriptors (``/proc/<pid>/fd/* -> socket:[inode]``).
"""

from __future__ import annotations

import ipaddress
import os
from pathlib import Path

from .faults import descendants

LISTEN_STATE = "0A"


def proc_address(hex_address: str) -> str:
    """``/proc/net/tcp*``'s ``0100007F:1F90`` (32-bit words, host byte order) as ``127.0.0.1:8080``."""
    host, port = hex_address.split(":")
    raw = b"".join(int(host[i:i + 8], 16).to_bytes(4, "little") for i in range(0, len(host), 8))
    ip = ipaddress.ip_address(raw)
    if ip.version == 4:
        return f"{ip}:{int(port, 16)}"
    shown = f"::ffff:{ip.ipv4_mapped}" if ip.ipv4_mapped else str(ip)  # as ss shows them
    return f"[{shown}]:{int(port, 16)}"


def listening_sockets() -> dict[str, str]:
    """Socket inode -> listening address of every TCP socket in LISTEN state (this network namespace)."""
    found = {}
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if len(fields) > 9 and fields[3] == LISTEN_STATE:
                found[fields[9]] = proc_address(fields[1])
    return found


def listeners_of(pids: set[int]) -> list[tuple[int, str]]:
    """(pid, address) of every listening TCP socket held by one of ``pids``, sorted."""
    sockets = listening_sockets()
    held = set()
    for pid in pids:
        try:
            links = list(Path(f"/proc/{pid}/fd").iterdir())
        except OSError:
            continue
        for link in links:
            try:
                target = os.readlink(link)
            except OSError:
                continue
            if target.startswith("socket:[") and target[8:-1] in sockets:
                held.add((pid, sockets[target[8:-1]]))
    return sorted(held)


def is_loopback(address: str) -> bool:
    """``127.0.0.0/8``, ``::1``, or an IPv4-mapped loopback (``[::ffff:127.0.0.1]:port``)."""
    host = address.rsplit(":", 1)[0].strip("[]")
    ip = ipaddress.ip_address(host)
    mapped = getattr(ip, "ipv4_mapped", None)
    return (mapped or ip).is_loopback


def tree_listeners(root: int | None = None) -> list[tuple[int, str]]:
    """(pid, address) of the listening sockets of ``root`` (default: this process) and its descendants."""
    root = os.getpid() if root is None else root
    return listeners_of({root, *descendants(root)})


def non_loopback_listeners(root: int | None = None) -> list[tuple[int, str]]:
    """The listeners of :func:`tree_listeners` on an address other than loopback (wanted: none)."""
    return [(pid, address) for pid, address in tree_listeners(root) if not is_loopback(address)]
