#!/usr/bin/env python3
"""Sends malformed LCM UDP datagrams to a multicast group: the fragment offset that
overflows liblcm 1.3.1's check (lcm-proj/lcm#628, 0xffffff9c), wrapping offsets, truncated
headers, impossible fragment numbers and sizes, unterminated channels, random bytes, and
short messages with garbage payloads on dmoc's channels. Run it only inside a private
network namespace (tests/hostile_datagrams_test.sh does): ttl 0, loopback.

usage: tools/scripts/hostile_datagrams.py [--group 239.255.76.67] [--port 7667] [--count N] [--seed S]
"""
import argparse
import random
import socket
import struct

SHORT, LONG = 0x4C433032, 0x4C433033
CHANNELS = [b"DMOC_STATE", b"DMOC_GOAL", b"DMOC_MAP", b"DMOC_PLAN", b"DMOC_SIM_STEP", b"X"]


def fragment(seq, size, offset, number, count, payload, channel=None):
    header = struct.pack(">IIIIHH", LONG, seq, size, offset, number, count)
    return header + (channel + b"\0" if channel is not None else b"") + payload


def crafted(rng, seq):
    """One round of hostile datagrams (a list of bytes objects)."""
    ch = rng.choice(CHANNELS)
    junk = bytes(rng.getrandbits(8) for _ in range(rng.randrange(1, 300)))
    return [
        # lcm-proj/lcm#628: fragment 0 opens a buffer, then an offset near UINT32_MAX.
        fragment(seq, 2000, 0, 0, 2, b"A" * 100, ch),
        fragment(seq, 2000, 0xFFFFFF9C, 1, 2, b"B" * 200),
        fragment(seq + 1, 2000, 0, 0, 3, b"A" * 100, ch),
        fragment(seq + 1, 2000, 0xFFFFFFFF - rng.randrange(0, 1000), 2, 3, junk),
        fragment(seq + 2, 0xFFFFFFFF, 0, 0, 2, junk, ch),  # a 4 GB message
        fragment(seq + 3, 100, 50, 1, 2, b"C" * 80),  # past its end
        fragment(seq + 4, 100, 0, 5, 2, junk),  # fragment number >= count
        fragment(seq + 5, 100, 0, 0, 0, junk, ch),  # zero fragments
        fragment(seq + 6, 100, 10, 0, 2, junk, ch),  # first fragment not at 0
        struct.pack(">IIII", LONG, seq, 100, 0),  # truncated long header
        struct.pack(">I", SHORT),  # truncated short header
        struct.pack(">II", SHORT, seq) + b"X" * 400,  # unterminated channel
        struct.pack(">II", SHORT, seq) + ch + b"\0" + junk,  # garbage payload
        struct.pack(">II", SHORT, seq) + ch + b"\0",  # empty payload
        junk,  # not LCM at all
    ]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--group", default="239.255.76.67")
    parser.add_argument("--port", type=int, default=7667)
    parser.add_argument("--count", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    rng = random.Random(args.seed)
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM, socket.IPPROTO_UDP)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 0)
    sock.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_LOOP, 1)
    sent, seq = 0, 1
    while sent < args.count:
        for datagram in crafted(rng, seq):
            sock.sendto(datagram, (args.group, args.port))
            sent += 1
        seq += 10
    print(f"sent {sent} crafted datagrams")


if __name__ == "__main__":
    main()
