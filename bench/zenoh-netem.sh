#!/usr/bin/env bash
# What the network costs a run (issue 12; not part of CI, needs root for the namespace).
#
# The server runs on this host; the takers run in a network namespace behind a veth pair
# whose both ends delay every packet by D ms with `tc netem` (one-way D, round trip 2D). On a
# kernel without sch_netem (containers often lack it) the delay comes from a user-space TCP
# relay on the host end of the veth instead (bench/delay_relay.py, D each way; it adds some
# 0.1 ms of its own per hop), and the table says which.
# For D in 0 (none), 1, 5, 20, 40 it runs the same 3-Takeaway run twice:
#   - lock-step: cycles per second, decision and exchange latency (p50/p99);
#   - real time (100 ms cycles): the server's deadline misses and the takers' deliveries given
#     up at their exchange deadline;
# and reads the veth's byte counters, so the bytes per decision are what crossed the wire:
# Zenoh's framing and TCP/IP headers included. Rows for shared memory and Zenoh over loopback
# on this host come first, measured in the same invocation.
#
#   sudo bench/zenoh-netem.sh [HOURS_LOCKSTEP] [HOURS_REALTIME]     (defaults 0.02 and 0.005)
set -euo pipefail
cd "$(dirname "$0")/.."
HOURS=${1:-0.02}
RT_HOURS=${2:-0.005}
BIN=target/release
cargo build --release --bins -q
WORK=$(mktemp -d /tmp/aarl-netem.XXXXXX)
NS=aarl-netem-$$
HOST_IF=aarl-s$$
NS_IF=aarl-t$$
cleanup() {
  pkill -f "$WORK" 2>/dev/null || true
  ip link del "$HOST_IF" 2>/dev/null || true
  ip netns del "$NS" 2>/dev/null || true
}
trap cleanup EXIT

# A 3-Takeaway AARL config: lock-step and real time.
"$BIN/aarl" run --takers 3 --hours 0.001 --seed 1 --transport in-process --quiet \
  --out "$WORK/template" >/dev/null
sed "s/^hours = .*/hours = $HOURS/" "$WORK/template/config.toml" > "$WORK/lockstep.toml"
sed "s/^hours = .*/hours = $RT_HOURS/; s/^realtime = .*/realtime = true/" \
  "$WORK/template/config.toml" > "$WORK/realtime.toml"

ip netns add "$NS"
ip link add "$HOST_IF" type veth peer name "$NS_IF"
ip link set "$NS_IF" netns "$NS"
ip addr add 10.77.0.1/24 dev "$HOST_IF"
ip link set "$HOST_IF" up
ip netns exec "$NS" ip addr add 10.77.0.2/24 dev "$NS_IF"
ip netns exec "$NS" ip link set "$NS_IF" up
ip netns exec "$NS" ip link set lo up

bytes() { echo $(( $(cat /sys/class/net/$HOST_IF/statistics/tx_bytes) + $(cat /sys/class/net/$HOST_IF/statistics/rx_bytes) )); }

NETEM=yes
tc qdisc replace dev "$HOST_IF" root netem delay 1ms 2>/dev/null || NETEM=no
tc qdisc del dev "$HOST_IF" root 2>/dev/null || true
cp bench/delay_relay.py "$WORK/relay.py"

# One run of config $1 into folder $2 with the takers behind the veth, delayed by $3 ms each
# way; prints its figures.
run_netem() {
  local config=$1 out=$2 delay=$3 port=7447 connect=7447
  mkdir -p "$out"
  cp "$config" "$out/config.toml"
  local relay=""
  if [ "$delay" -gt 0 ] && [ "$NETEM" = no ]; then
    connect=7448
    python3 "$WORK/relay.py" 10.77.0.1 $connect 127.0.0.1 $port "$delay" &
    relay=$!
    sleep 0.3
  fi
  local before; before=$(bytes)
  "$BIN/aarl-server" --config "$out/config.toml" --listen "tcp/0.0.0.0:$port" >"$out/server.log" 2>&1 &
  local server=$!
  local takers=()
  for i in 1 2 3; do
    ip netns exec "$NS" "$BIN/aarl-taker" --config "$out/config.toml" \
      --connect "tcp/10.77.0.1:$connect" --taker "$i" >"$out/taker-$i.log" 2>&1 &
    takers+=($!)
  done
  wait "$server"
  wait "${takers[@]}"
  local after; after=$(bytes)
  if [ -n "$relay" ]; then kill "$relay"; wait "$relay" 2>/dev/null || true; fi
  python3 - "$out" $((after - before)) <<'EOF'
import json, sys, pathlib
out, wire = pathlib.Path(sys.argv[1]), int(sys.argv[2])
s = json.loads((out / "logs/server-stats.json").read_text())
t = [json.loads((out / f"logs/taker-{i}-stats.json").read_text()) for i in (1, 2, 3)]
sess = s["session"]
def pct(buckets, q):
    total = sum(c for _, c in buckets)
    if total == 0:
        return 0.0
    seen = 0
    for v, c in sorted(buckets):
        seen += c
        if seen >= q * total:
            return v / 1000.0
    return buckets[-1][0] / 1000.0
exch = [b for x in t for b in x["exchange"]["exchange_latency_ns"]]
dec = s["exchange"]["decision_latency_ns"]
given_up = sum(x["counters"].get("deliveries_given_up", 0) for x in t)
decisions = max(sess["decisions"], 1)
# Frames on the veth: the server's observations and stop, each taker's arguments (in once,
# relayed out to its N-1 teammates, all behind the veth) and actions.
frames = s["exchange"]["observations_sent"] + sum(x["exchange"]["actions_sent"] for x in t) \
    + sum(x["exchange"]["argument_messages_sent"] for x in t) * 3
payload = s["exchange"].get("wire_bytes_sent", 0) + sum(x["exchange"].get("wire_bytes_sent", 0) for x in t) \
    + sum(x["exchange"].get("argument_wire_bytes", 0) for x in t)
print(json.dumps({
    "cycles_per_second": sess["cycles"] / sess["wall_seconds"],
    "decision_p50_us": pct(dec, 0.5), "decision_p99_us": pct(dec, 0.99),
    "exchange_p50_us": pct(exch, 0.5), "exchange_p99_us": pct(exch, 0.99),
    "wire_bytes_per_decision_per_taker": wire / decisions / 3,
    "payload_bytes_per_decision_per_taker": payload / decisions / 3,
    "overhead_bytes_per_frame": (wire - payload) / max(frames, 1),
    "deadline_misses": sess["deadline_misses"], "given_up": given_up,
    "decisions": sess["decisions"],
}))
EOF
}

# Shared memory and Zenoh over loopback, through `aarl run` (summary.json).
loopback() {
  local transport=$1
  "$BIN/aarl" run --config "$WORK/lockstep.toml" --transport "$transport" --quiet \
    --out "$WORK/lo-$transport" >/dev/null
  python3 - "$WORK/lo-$transport/summary.json" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1])); m = s["messages"]
print(json.dumps({
    "cycles_per_second": s["cycles_per_second"],
    "decision_p50_us": m["decision_latency_us"]["p50"], "decision_p99_us": m["decision_latency_us"]["p99"],
    "exchange_p50_us": m["exchange_latency_us"]["p50"], "exchange_p99_us": m["exchange_latency_us"]["p99"],
    "payload_bytes_per_delivery": m["payload_bytes_per_delivery"],
}))
EOF
}

echo "# aarl over the network: 3-Takeaway, $HOURS h lock-step, $RT_HOURS h real time ($(date -u +%F))"
echo
echo "Delay: $([ "$NETEM" = yes ] && echo 'tc netem on both veth ends' || echo 'no sch_netem in this kernel: user-space relay (bench/delay_relay.py)')."
echo "Bytes on the wire: everything the veth carried both ways (observations, arguments in and"
echo "relayed out, actions; Zenoh framing, keep-alives, TCP/IP headers and ACKs) per decision and"
echo "taker, then payload / overhead per frame."
echo
echo "| transport | lock-step cycles/s | decision p50 / p99 (µs) | exchange p50 / p99 (µs) | bytes / decision / taker on the wire | real time: actions late (of taker decisions) | arguments given up (of deliveries) |"
echo "| --- | ---: | --- | --- | ---: | ---: | ---: |"
row() {  # label lockstep-json realtime-json-or-empty
  python3 - "$@" <<'EOF'
import json, sys
label, a = sys.argv[1], json.loads(sys.argv[2])
b = json.loads(sys.argv[3]) if len(sys.argv) > 3 and sys.argv[3] else None
wire = a.get("wire_bytes_per_decision_per_taker")
if wire is not None:
    wire = (f"{wire:.0f} (payload {a['payload_bytes_per_decision_per_taker']:.0f}, "
            f"{a['overhead_bytes_per_frame']:.0f} B overhead / frame)")
else:
    wire = f"argument payload {a['payload_bytes_per_delivery']:.1f} B / delivery"
# Per taker and decision: a miss is an action the server did not have by the cycle's end;
# a delivery given up is one teammate's arguments a taker stopped waiting for.
rt = ((f"{b['deadline_misses']} of {b['decisions'] * 3}", f"{b['given_up']} of {b['decisions'] * 6}")
      if b else ("–", "–"))
print(f"| {label} | {a['cycles_per_second']:.0f} | {a['decision_p50_us']:.0f} / {a['decision_p99_us']:.0f} | "
      f"{a['exchange_p50_us']:.0f} / {a['exchange_p99_us']:.0f} | {wire} | {rt[0]} | {rt[1]} |")
EOF
}
row "shm (this host)" "$(loopback shm)"
row "zenoh, loopback" "$(loopback zenoh)"
for d in 0 1 5 20 40; do
  if [ "$d" -gt 0 ] && [ "$NETEM" = yes ]; then
    tc qdisc replace dev "$HOST_IF" root netem delay "${d}ms"
    ip netns exec "$NS" tc qdisc replace dev "$NS_IF" root netem delay "${d}ms"
  fi
  ls_json=$(run_netem "$WORK/lockstep.toml" "$WORK/ls-$d" "$d")
  rt_json=$(run_netem "$WORK/realtime.toml" "$WORK/rt-$d" "$d")
  row "zenoh, veth + ${d} ms each way" "$ls_json" "$rt_json"
done
