#!/usr/bin/env python3
"""A link with a delay, for network tests on a kernel without sch_netem (tests/integration/netns_lib.sh).

Makes two TAP devices and copies every Ethernet frame from one to the other after a fixed delay,
both ways, in order: a veth pair that is slow. The near end joins a bridge in one network
namespace, the far end gets an address in another, so the processes in the far namespace reach
the rest as through a veth, only later by the delay. Each direction is a FIFO: one delay for all
frames keeps their order, as a cable does.

  tap_delay.py --near-ns BASE --near-name vb2 --bridge br0 --far-ns V2 --far-name va2 \\
               --address 198.51.100.12/24 --delay-file FILE

FILE holds the one-way delay in milliseconds; it is read at the start and again on SIGHUP, so a
test can slow the link between runs. "ready" goes to stdout once both ends are up; on SIGTERM
the relay prints what it carried (frames and bytes each way) to stderr and exits 0, as it does
when the process that started it is gone. The devices are not persistent: they go with the
relay. Needs root.
"""
import argparse
import collections
import fcntl
import os
import select
import signal
import struct
import subprocess
import sys
import time

TUNSETIFF = 0x400454CA
IFF_TAP = 0x0002
IFF_NO_PI = 0x1000
MAX_FRAME = 65536


def open_tap(name):
    fd = os.open("/dev/net/tun", os.O_RDWR | os.O_NONBLOCK)
    fcntl.ioctl(fd, TUNSETIFF, struct.pack("16sH", name.encode(), IFF_TAP | IFF_NO_PI))
    return fd


def ip(*words):
    result = subprocess.run(["ip", *words], capture_output=True, text=True)
    if result.returncode != 0:
        sys.exit(f"tap_delay: ip {' '.join(words)}: {result.stderr.strip()}")


def read_delay_s(path):
    text = open(path).read().strip()
    try:
        delay_ms = float(text)
    except ValueError:
        sys.exit(f"tap_delay: {path}: '{text[:40]}' is not a delay in milliseconds")
    if not 0.0 <= delay_ms <= 10_000.0:
        sys.exit(f"tap_delay: {path}: {delay_ms} ms is outside 0..10000 ms")
    return delay_ms / 1000.0


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--near-ns", required=True, help="namespace of the near end (it joins --bridge there)")
    parser.add_argument("--near-name", required=True)
    parser.add_argument("--bridge", required=True)
    parser.add_argument("--far-ns", required=True, help="namespace of the far end (it gets --address there)")
    parser.add_argument("--far-name", required=True)
    parser.add_argument("--address", required=True, help="the far end's address, CIDR")
    parser.add_argument("--delay-file", required=True, help="the one-way delay [ms], read again on SIGHUP")
    args = parser.parse_args()

    delay_s = read_delay_s(args.delay_file)
    near, far = open_tap(args.near_name), open_tap(args.far_name)
    ip("link", "set", args.near_name, "netns", args.near_ns)
    ip("-n", args.near_ns, "link", "set", args.near_name, "master", args.bridge, "up")
    ip("link", "set", args.far_name, "netns", args.far_ns)
    ip("-n", args.far_ns, "addr", "add", args.address, "dev", args.far_name)
    ip("-n", args.far_ns, "link", "set", args.far_name, "up")

    state = {"reload": False, "stop": False}
    signal.signal(signal.SIGHUP, lambda *_: state.update(reload=True))
    signal.signal(signal.SIGTERM, lambda *_: state.update(stop=True))
    signal.signal(signal.SIGINT, lambda *_: state.update(stop=True))

    # queued[fd]: (due time, frame) to write into fd, in arrival order.
    queued = {near: collections.deque(), far: collections.deque()}
    other = {near: far, far: near}
    carried = {near: [0, 0], far: [0, 0]}  # frames and bytes that came in at that end
    parent = os.getppid()
    print("ready", flush=True)
    while not state["stop"]:
        if os.getppid() != parent:
            break  # the test that started it is gone (ctest's SIGKILL): the taps go with us
        if state["reload"]:
            state["reload"] = False
            delay_s = read_delay_s(args.delay_file)
            print(f"tap_delay: one-way delay now {delay_s * 1000:.1f} ms", file=sys.stderr, flush=True)
        now = time.monotonic()
        for fd, queue in queued.items():
            while queue and queue[0][0] <= now:
                try:
                    os.write(fd, queue.popleft()[1])
                except OSError:
                    pass  # the far end is down (a test cut it): the frame is lost, as on a wire
        due = [queue[0][0] for queue in queued.values() if queue]
        timeout = max(0.0, min(due) - time.monotonic()) if due else 0.5
        try:
            readable, _, _ = select.select([near, far], [], [], timeout)
        except InterruptedError:
            continue
        arrived = time.monotonic()
        for fd in readable:
            while True:
                try:
                    frame = os.read(fd, MAX_FRAME)
                except OSError:  # BlockingIOError: nothing more for now; else the device is gone
                    break
                carried[fd][0] += 1
                carried[fd][1] += len(frame)
                queued[other[fd]].append((arrived + delay_s, frame))
    print(f"tap_delay: {args.far_name} -> {args.near_name}: {carried[far][0]} frames, {carried[far][1]} bytes; "
          f"{args.near_name} -> {args.far_name}: {carried[near][0]} frames, {carried[near][1]} bytes",
          file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
