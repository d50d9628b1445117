#!/usr/bin/env bash
# A test bed of "hosts" on one machine: network namespaces, each with its own IP stack, joined by
# veth pairs to a Linux bridge that lives in a "switch" namespace of its own (so nothing of it is
# in the root namespace and no host has a route to a real network). Needs root and iproute2.
#
#   deploy/hosts.sh up      --prefix P --hosts N [--net NET]   make hosts h1..hN (10.77.NET.i/24)
#   deploy/hosts.sh down    --prefix P                         remove every namespace named P-*
#   deploy/hosts.sh run     --prefix P HOST CMD [ARG...]       exec CMD inside HOST (same pid)
#   deploy/hosts.sh switch  --prefix P CMD [ARG...]            exec CMD inside the switch (br0)
#   deploy/hosts.sh list    --prefix P                         one line per host: name ns addr link
#   deploy/hosts.sh addr    --prefix P HOST                    print HOST's IPv4 address
#   deploy/hosts.sh ns      --prefix P HOST                    print HOST's namespace name
#   deploy/hosts.sh cut     --prefix P HOST                    pull HOST's cable (switch port down)
#   deploy/hosts.sh restore --prefix P HOST                    plug it back (switch port up)
#   deploy/hosts.sh check   --prefix P                         can namespaces be made here?
#
# HOST is h<i> or <i> (1-based). Names: namespaces P-h<i> and P-sw; in a host its interface is
# eth0, in the switch the bridge is br0 with ports p<i>. Each host has loopback up, its address,
# a multicast route 224.0.0.0/4 on eth0 and no default route. The bridge's multicast snooping is
# off, so multicast (SPDP) is flooded to every host. `down` also kills what still runs inside the
# namespaces (left by a crashed test), and is a no-op when there is nothing to remove.
# Link faults use `ip link` only (no netem, nftables or iptables are needed): a cut sets the
# switch side of the host's veth down, so the host keeps its addresses and routes and sees
# NO-CARRIER, like a pulled cable.
#
# Exit codes: 0 ok, 1 failure, 2 usage, 77 namespaces impossible here (not root, no `ip`, or
# `ip netns add` refused, e.g. in an unprivileged container): tests skip on 77 with the message.
set -Eeuo pipefail

usage() { sed -n '2,/^set -Eeuo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; }
die() { echo "hosts.sh: $*" >&2; exit 1; }
usage_error() { echo "hosts.sh: $*" >&2; echo "usage: see deploy/hosts.sh --help" >&2; exit 2; }
impossible() { echo "hosts.sh: cannot make network namespaces here: $*" >&2; exit 77; }

prefix="" net=77 hosts="" command="" args=()
while [ $# -gt 0 ]; do
  if [ -n "$command" ] && [ ${#args[@]} -gt 0 ]; then args+=("$1"); shift; continue; fi
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --prefix) [ $# -ge 2 ] || usage_error "--prefix needs a value"; prefix="$2"; shift 2 ;;
    --net) [ $# -ge 2 ] || usage_error "--net needs a value"; net="$2"; shift 2 ;;
    --hosts) [ $# -ge 2 ] || usage_error "--hosts needs a value"; hosts="$2"; shift 2 ;;
    --*) usage_error "unknown option $1" ;;
    *) if [ -z "$command" ]; then command="$1"; else args+=("$1"); fi; shift ;;
  esac
done
[ -n "$command" ] || usage_error "no command (up, down, run, switch, list, addr, ns, cut, restore, check)"
[ -n "$prefix" ] || usage_error "--prefix is required (e.g. --prefix skt95), so that parallel users never share names"
# Short and plain: namespace names P-h<i> must stay readable and safe in globs.
[[ "$prefix" =~ ^[a-z][a-z0-9]{0,9}$ ]] || usage_error "--prefix '$prefix': 1-10 of [a-z0-9], starting with a letter"
[[ "$net" =~ ^[0-9]+$ ]] && [ "$net" -le 255 ] || usage_error "--net '$net': 0..255 (addresses 10.77.NET.i)"

switch_ns="$prefix-sw"

require_root() {
  command -v ip >/dev/null 2>&1 || impossible "'ip' (iproute2) is not installed"
  [ "$(id -u)" -eq 0 ] || impossible "not root (uid $(id -u)); namespaces need root"
}

# Host argument (h3 or 3) -> index.
host_index() {
  local h="${1#h}"
  [[ "$h" =~ ^[1-9][0-9]*$ ]] || usage_error "host '$1': expected h<i> or <i>, i >= 1"
  ip netns list 2>/dev/null | awk '{print $1}' | grep -qx "$prefix-h$h" ||
    die "host '$1': no namespace $prefix-h$h (is the test bed up? deploy/hosts.sh list --prefix $prefix)"
  echo "$h"
}

namespaces() { ip netns list 2>/dev/null | awk '{print $1}' | grep "^$prefix-" || true; }

cmd_check() {
  require_root
  local probe="$prefix-probe" err
  err="$(ip netns add "$probe" 2>&1)" || impossible "'ip netns add $probe' failed: $err"
  ip netns delete "$probe"
  echo "hosts.sh: network namespaces can be made here"
}

cmd_down() {
  require_root
  local ns pids
  for ns in $(namespaces); do
    # Whatever a crashed user left running in there: the namespace would outlive its name.
    pids="$(ip netns pids "$ns" 2>/dev/null || true)"
    if [ -n "$pids" ]; then
      kill -TERM $pids 2>/dev/null || true
      sleep 0.2
      pids="$(ip netns pids "$ns" 2>/dev/null || true)"
      [ -z "$pids" ] || kill -KILL $pids 2>/dev/null || true
    fi
    ip netns delete "$ns" 2>/dev/null || true
  done
}

cmd_up() {
  [[ "$hosts" =~ ^[1-9][0-9]*$ ]] && [ "$hosts" -le 250 ] || usage_error "up needs --hosts N (1..250)"
  require_root
  [ -z "$(namespaces)" ] || die "namespaces with prefix '$prefix' exist already ($(namespaces | tr '\n' ' ')); run down first"
  local err
  err="$(ip netns add "$switch_ns" 2>&1)" || impossible "'ip netns add $switch_ns' failed: $err"
  # Any failure half-way leaves nothing behind.
  trap 'cmd_down' ERR
  ip -n "$switch_ns" link set lo up
  ip -n "$switch_ns" link add br0 type bridge mcast_snooping 0
  ip -n "$switch_ns" link set br0 up
  local i ns
  for ((i = 1; i <= hosts; ++i)); do
    ns="$prefix-h$i"
    ip netns add "$ns"
    # Both ends are created straight in their namespaces: no name is ever taken in the root one.
    ip link add eth0 netns "$ns" type veth peer name "p$i" netns "$switch_ns"
    ip -n "$switch_ns" link set "p$i" master br0 up
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "10.77.$net.$i/24" dev eth0
    ip -n "$ns" link set eth0 up
    ip -n "$ns" route add 224.0.0.0/4 dev eth0
  done
  trap - ERR
  cmd_list
}

host_addr() { ip -n "$prefix-h$1" -4 -o addr show dev eth0 | awk '{print $4}' | cut -d/ -f1; }

cmd_list() {
  require_root
  local ns i state
  for ns in $(namespaces | grep -- "-h[0-9]*$" | awk -F-h '{print $NF, $0}' | sort -n | cut -d' ' -f2); do
    i="${ns##*-h}"
    state="$(ip -n "$switch_ns" -o link show "p$i" 2>/dev/null | grep -q 'state UP' && echo up || echo cut)"
    echo "h$i $ns $(host_addr "$i") $state"
  done
}

set_port() {
  require_root
  [ ${#args[@]} -eq 1 ] || usage_error "$command needs exactly one HOST"
  local i
  i="$(host_index "${args[0]}")"
  ip -n "$switch_ns" link set "p$i" "$1"
  # Belt and braces: the host's routes survive a carrier loss, but put the multicast one back if not.
  [ "$1" = down ] || ip -n "$prefix-h$i" route replace 224.0.0.0/4 dev eth0
}

case "$command" in
  check) cmd_check ;;
  up) cmd_up ;;
  down) cmd_down ;;
  list) cmd_list ;;
  cut) set_port down ;;
  restore) set_port up ;;
  addr|ns)
    require_root
    [ ${#args[@]} -eq 1 ] || usage_error "$command needs exactly one HOST"
    i="$(host_index "${args[0]}")"
    if [ "$command" = addr ]; then host_addr "$i"; else echo "$prefix-h$i"; fi ;;
  run)
    require_root
    [ ${#args[@]} -ge 2 ] || usage_error "run needs HOST and a command"
    i="$(host_index "${args[0]}")"
    # exec, and `ip netns exec` execs too: the caller's pid is the command's pid.
    exec ip netns exec "$prefix-h$i" "${args[@]:1}" ;;
  switch)
    require_root
    [ ${#args[@]} -ge 1 ] || usage_error "switch needs a command"
    ip netns list | awk '{print $1}' | grep -qx "$switch_ns" || die "no switch namespace $switch_ns (is the test bed up?)"
    exec ip netns exec "$switch_ns" "${args[@]}" ;;
  *) usage_error "unknown command '$command'" ;;
esac
