# Hosts in network namespaces for the drivers and benches (sourced): a
# bridge in namespace ${NS}b and a namespace per host, each joined to the
# bridge by a veth pair capped at 1 Gbit/s both ways (tc tbf).  The caller
# defines NS (a prefix of its own), skip (how it gives up) and an exit trap
# that runs `ip netns del "$NS$h"` for every h in HOSTS.

# addr_of H: host H's address: nI 198.18.0.(10 + I), c .20, x .30.
addr_of() {
	case $1 in n*) echo "198.18.0.$((10 + ${1#n}))" ;; c) echo 198.18.0.20 ;; x) echo 198.18.0.30 ;; esac
}
netns_cap() { tc -n "$1" qdisc add dev "$2" root tbf rate 1gbit burst 512kb latency 20ms; }

# netns_hosts H...: the bridge, then host H of each name, into HOSTS.
netns_hosts() {
	ip netns add "${NS}b" 2> /dev/null || skip "cannot make a network namespace"
	HOSTS=b
	ip -n "${NS}b" link set lo up && ip -n "${NS}b" link add br0 type bridge &&
		ip -n "${NS}b" link set br0 up || skip "cannot make a bridge"
	for h in "$@"; do
		ip netns add "$NS$h" || skip "cannot make namespace $NS$h"
		HOSTS="$HOSTS $h"
		ip -n "${NS}b" link add "v$h" type veth peer name eth0 netns "$NS$h" &&
			ip -n "${NS}b" link set "v$h" master br0 up && ip -n "$NS$h" link set lo up &&
			ip -n "$NS$h" addr add "$(addr_of "$h")/24" dev eth0 &&
			ip -n "$NS$h" link set eth0 up &&
			netns_cap "$NS$h" eth0 && netns_cap "${NS}b" "v$h" ||
			skip "cannot link $h to the bridge"
	done
}
