"""
Choosing a free ROS_DOMAIN_ID for a session (``python -m pf_ros.domain``).

A session's nodes talk on one DDS domain; two sessions on one domain would cross-talk. The
safe range is 0..101 (above it, on Linux, a domain's ports reach the ephemeral range; ROS 2
docs). A domain is taken when a process on this machine has bound one of its UDP ports
(RTPS: 7400 + 250 * domain, 250 ports each; read from /proc/net/udp and udp6) or when another
session claimed it (a claim file ``<dir>/<domain>.claim`` holding the claimer's pid, made with
O_EXCL so that two sessions starting at once never pick the same one; a dead pid's claim is
void). ``main`` prints the chosen domain and leaves the claim to the given pid (the session
script's), which removes it when it ends (or not: a dead pid frees it).
"""
import argparse
import os
import random
import sys
import tempfile
from typing import Iterable, List, Optional, Set

#: the domains a session may use (0: the default most ROS users are on, left alone)
SAFE = range(1, 102)
PORT_BASE, DOMAIN_GAIN = 7400, 250
CLAIMS = os.path.join(tempfile.gettempdir(), 'pf_domains')


def bound_domains(tables: Iterable[str] = ('/proc/net/udp', '/proc/net/udp6')) -> Set[int]:
    """Return the domains some local UDP socket is bound in (unreadable tables: none)."""
    out: Set[int] = set()
    for path in tables:
        try:
            with open(path, encoding='ascii') as fh:
                next(fh, None)
                for line in fh:
                    port = int(line.split()[1].rsplit(':', 1)[1], 16)
                    if port >= PORT_BASE:
                        out.add((port - PORT_BASE) // DOMAIN_GAIN)
        except (OSError, ValueError, IndexError):
            continue
    return out


def alive(pid: int) -> bool:
    """Tell whether process ``pid`` runs (a zombie counts as dead)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:  # a zombie child of our parent shell counts as dead
        with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
            return fh.read().split(')')[-1].split()[0] != 'Z'
    except OSError:
        return True


def claim(domain: int, pid: int, folder: str = CLAIMS) -> bool:
    """Claim ``domain`` for ``pid``; False when a live process holds it."""
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, f'{domain}.claim')
    for _ in range(2):
        try:
            fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
        except FileExistsError:
            try:
                with open(path, encoding='ascii') as fh:
                    holder = int(fh.read().strip() or 0)
            except (OSError, ValueError):
                holder = 0
            if holder and alive(holder):
                return False
            try:
                os.remove(path)  # a dead session's claim
            except FileNotFoundError:
                pass
            continue
        with os.fdopen(fd, 'w') as fh:
            fh.write(str(pid))
        return True
    return False


def free_domain(pid: int, rng: Optional[random.Random] = None, folder: str = CLAIMS,
                candidates: Iterable[int] = SAFE) -> int:
    """Return a domain of ``candidates`` no local process uses, claimed for ``pid``."""
    rng = rng or random.SystemRandom()
    used = bound_domains()
    order: List[int] = [d for d in candidates if d not in used]
    rng.shuffle(order)
    for d in order:
        if claim(d, pid, folder):
            return d
    raise RuntimeError(f'no free ROS_DOMAIN_ID in {candidates}: set one by hand')


def release(domain: int, folder: Optional[str] = None) -> None:
    """Remove ``domain``'s claim (none: nothing to do)."""
    try:
        os.remove(os.path.join(folder or CLAIMS, f'{domain}.claim'))
    except FileNotFoundError:
        pass


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(description='print a free ROS_DOMAIN_ID (1..101), '
                                                 'claimed for --pid')
    parser.add_argument('--pid', type=int, default=os.getppid(),
                        help='the process the claim belongs to (default: the caller)')
    parser.add_argument('--release', type=int, metavar='DOMAIN',
                        help="remove this domain's claim instead")
    opts = parser.parse_args(argv)
    if opts.release is not None:
        release(opts.release)
        return 0
    try:
        print(free_domain(opts.pid))
    except RuntimeError as exc:
        print(f'pf_ros.domain: {exc}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
