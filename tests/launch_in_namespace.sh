#!/bin/sh
# Run a command in this (new, empty) network namespace with IPv4 multicast on loopback, so
# python-can's udp_multicast traffic stays on the machine. Used as: unshare -n sh THIS CMD...
set -e
ip link set lo up
ip link set lo multicast on
ip route add 239.0.0.0/8 dev lo
exec "$@"
