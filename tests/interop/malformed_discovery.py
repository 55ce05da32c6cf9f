#!/usr/bin/env python3
"""Sends hand-made RTPS participant announcements (SPDP DATA(p)) that a foreign or broken peer
could send, to the SPDP multicast group and to a unicast discovery port of one domain. Used by
tests/interop/foreign_peer_netns.sh, only inside a network namespace it made: each case is one
or more UDP datagrams; the test then checks that the container is still running and still
delivers samples.

usage: malformed_discovery.py DOMAIN TARGET_HOST [CASE...]   (no case: every case)
The fake participants' own locators point at TARGET_HOST's /24 with the last octet 77 (no host
answers there).
Prints one line per case sent.
"""

import socket
import struct
import sys

PB, DG, D2, D0 = 7400, 250, 1, 0  # RTPS well-known port parameters (d0: multicast discovery)

PID_SENTINEL = 0x0001
PID_PARTICIPANT_LEASE_DURATION = 0x0002
PID_DOMAIN_ID = 0x000F
PID_PROTOCOL_VERSION = 0x0015
PID_VENDORID = 0x0016
PID_USER_DATA = 0x002C
PID_DEFAULT_UNICAST_LOCATOR = 0x0031
PID_METATRAFFIC_UNICAST_LOCATOR = 0x0032
PID_METATRAFFIC_MULTICAST_LOCATOR = 0x0033
PID_PARTICIPANT_GUID = 0x0050
PID_BUILTIN_ENDPOINT_SET = 0x0058
PID_PROPERTY_LIST = 0x0059
PID_ENTITY_NAME = 0x0062

LOCATOR_UDPV4 = 1
LOCATOR_SHM = 16  # Fast DDS shared memory, and Cyclone's iceoryx (NN_LOCATOR_KIND_SHEM) alike


def param(pid, value):
    value += b"\0" * (-len(value) % 4)
    return struct.pack("<HH", pid, len(value)) + value


def raw_param(pid, length, value):
    """A parameter whose length field says `length` whatever the value holds."""
    return struct.pack("<HH", pid, length) + value


def locator(kind, port, address16):
    return struct.pack("<iI", kind, port) + address16


def udpv4(host, port):
    return locator(LOCATOR_UDPV4, port, b"\0" * 12 + socket.inet_aton(host))


def prefix(n):
    # A vendor prefix no real participant uses, then the case number.
    return b"\x7f\x7f\x10\x14" + struct.pack(">Q", n)


def spdp(guid_prefix, params, sn=1, vendor=b"\x01\x10", octets_to_next=None):
    payload = b"\x00\x03\x00\x00" + b"".join(params)  # PL_CDR_LE
    body = struct.pack("<HH", 0, 16) + bytes.fromhex("000100c7") + bytes.fromhex("000100c2")
    body += struct.pack("<iI", 0, sn) + payload
    length = len(body) if octets_to_next is None else octets_to_next
    sub = struct.pack("<BBH", 0x15, 0x05, length) + body  # DATA, little endian, data present
    return b"RTPS\x02\x03" + vendor + guid_prefix + sub


def standard(guid_prefix, domain, host, extra=(), lease_s=10, locators=None):
    if locators is None:
        locators = [
            param(PID_METATRAFFIC_UNICAST_LOCATOR, udpv4(host, 7999)),
            param(PID_DEFAULT_UNICAST_LOCATOR, udpv4(host, 7998)),
        ]
    return [
        param(PID_PROTOCOL_VERSION, b"\x02\x03"),
        param(PID_VENDORID, b"\x01\x10"),
        param(PID_PARTICIPANT_GUID, guid_prefix + bytes.fromhex("000001c1")),
        param(PID_DOMAIN_ID, struct.pack("<I", domain)),
        param(PID_BUILTIN_ENDPOINT_SET, struct.pack("<I", 0x3F)),
        param(PID_PARTICIPANT_LEASE_DURATION, struct.pack("<iI", lease_s, 0)),
        *locators,
        *extra,
        param(PID_SENTINEL, b""),
    ]


def cases(domain, host):
    """(name, [datagram, ...]) for every case."""
    out = []
    n = 0

    def add(name, datagrams):
        out.append((name, datagrams))

    def p():
        nonlocal n
        n += 1
        return prefix(n)

    g = p()
    add("unknown_locator_kind", [spdp(g, standard(g, domain, host, locators=[
        param(PID_METATRAFFIC_UNICAST_LOCATOR, locator(0x7FFFFFF0, 7999, b"\x11" * 16)),
        param(PID_DEFAULT_UNICAST_LOCATOR, locator(-5, 7998, b"\x22" * 16))]))])
    g = p()
    add("foreign_shm_locator", [spdp(g, standard(g, domain, host, locators=[
        param(PID_METATRAFFIC_UNICAST_LOCATOR, locator(LOCATOR_SHM, 7999, b"U" + b"\x5a" * 15)),
        param(PID_DEFAULT_UNICAST_LOCATOR, locator(LOCATOR_SHM, 0, b"\x00" * 16)),
        param(PID_METATRAFFIC_UNICAST_LOCATOR, udpv4(host, 7999))]))])
    g = p()
    add("many_locators", [spdp(g, standard(g, domain, host, locators=[
        param(PID_METATRAFFIC_UNICAST_LOCATOR, udpv4(host, 20000 + i)) for i in range(600)]))])
    g = p()
    add("odd_ports_and_addresses", [spdp(g, standard(g, domain, host, locators=[
        param(PID_METATRAFFIC_UNICAST_LOCATOR, udpv4(host, 0)),
        param(PID_METATRAFFIC_UNICAST_LOCATOR, udpv4(host, 0xFFFFFFFF)),
        param(PID_DEFAULT_UNICAST_LOCATOR, udpv4("239.255.0.1", 7401)),
        param(PID_METATRAFFIC_MULTICAST_LOCATOR, udpv4("0.0.0.0", 7400)),
        param(PID_METATRAFFIC_UNICAST_LOCATOR, udpv4("255.255.255.255", 7999))]))])
    g = p()
    add("parameter_overruns_message", [spdp(g, standard(g, domain, host)[:-1] + [
        raw_param(PID_USER_DATA, 0xFFF0, b"enclave=/;")])])
    g = p()
    add("huge_user_data", [spdp(g, standard(g, domain, host, extra=[
        param(PID_USER_DATA, struct.pack("<I", 60000) + b"x" * 60000)]))])
    g = p()
    add("string_length_lies", [spdp(g, standard(g, domain, host, extra=[
        param(PID_ENTITY_NAME, struct.pack("<I", 0xFFFFFFFF) + b"abcd"),
        param(PID_USER_DATA, struct.pack("<I", 0x7FFFFFFF) + b"ab")]))])
    g = p()
    add("property_list_lies", [spdp(g, standard(g, domain, host, extra=[
        param(PID_PROPERTY_LIST, struct.pack("<I", 0x10000000) + b"\x05\0\0\0name\0\0\0\0")]))])
    g = p()
    add("submessage_longer_than_datagram",
        [spdp(g, standard(g, domain, host), octets_to_next=0xFFF0)])
    g = p()
    add("no_sentinel", [spdp(g, standard(g, domain, host)[:-1])])
    add("garbage_datagrams", [b"", b"RTPS", b"RTPS\x02\x03\x01\x10" + b"\0" * 12,
                              b"RTPS\x02\x03\x01\x10" + b"\x01" * 12 + b"\x15\x05\x04\x00",
                              bytes(range(256)) * 4])
    g = p()
    add("lease_zero_then_silence", [spdp(g, standard(g, domain, host, lease_s=0))])
    g = p()
    add("sequence_number_extremes", [spdp(g, standard(g, domain, host), sn=0),
                                     spdp(g, standard(g, domain, host), sn=0xFFFFFFFF)])
    flood = []
    for _ in range(300):
        g = p()
        flood.append(spdp(g, standard(g, domain, host, lease_s=3)))
    add("flood_of_participants", flood)
    return out


def main(argv):
    if len(argv) < 3:
        sys.stderr.write(__doc__)
        return 2
    domain, target = int(argv[1]), argv[2]
    host = ".".join(target.split(".")[:3] + ["77"])
    wanted = set(argv[3:])
    multicast = ("239.255.0.1", PB + DG * domain + D0)
    unicast = [(target, PB + DG * domain + 10 + 2 * i) for i in range(4)]  # participant ids 0..3
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.setsockopt(socket.IPPROTO_IP, socket.IP_MULTICAST_TTL, 1)
    for name, datagrams in cases(domain, host):
        if wanted and name not in wanted:
            continue
        for d in datagrams:
            for to in [multicast] + unicast:
                try:
                    s.sendto(d, to)
                except OSError as e:  # an empty or oversized datagram may be refused locally
                    print(f"{name}: not sent to {to}: {e}")
        print(f"sent {name} ({len(datagrams)} datagrams)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
