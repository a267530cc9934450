#!/usr/bin/env bash
# Figures of one reasoner serving a fleet, on loopback (a real zenohd, the reasoner-service and
# eight `robot-agent explore --reasoner remote` processes):
#
#   scripts/fleet-figures.sh OUT_DIR
#
# 1. Fleet: a fresh reasoner serves the eight robots at once (small indoor/forest/warehouse
#    worlds, seeds 1-3); its VmRSS is sampled every 0.2 s, its VmHWM read when all are done,
#    its VmRSS and the robots it still tracks read 3 s after they left, and its heuristic
#    answer latency (graph arrival to path publication) taken from its stop summary.
# 2. Alone: each robot again (same world, seed, pace), one at a time, with a fresh reasoner.
# 3. Load: the example `fleet_load` declares $FARE_LOAD_ROBOTS (500) new robot ids with graphs,
#    then drops them, $FARE_LOAD_ROUNDS (3) times, against a reasoner allowed that many; the
#    reasoner's VmRSS when it serves them and after it forgot them, each round.
# Writes OUT_DIR/fleet.csv (robot, world, seed, distance alone and in the fleet), OUT_DIR/table.md,
# and every process's logs under OUT_DIR/logs.
#
# Environment: FARE_ZENOHD (zenohd 1.10.2; default ~/.cache/fare-tools/bin/zenohd), FARE_BIN
# (folder of robot-agent and reasoner-service; default target/debug), FARE_FLEET_HZ (decisions
# per second of every robot, default 10), FARE_FLEET_PORT (router port, default 7461).
set -euo pipefail

[ $# -eq 1 ] || { echo "usage: $0 OUT_DIR" >&2; exit 2; }
here="$(cd "$(dirname "$0")/.." && pwd)"
out="$(mkdir -p "$1" && cd "$1" && pwd)"
bin="${FARE_BIN:-$here/target/debug}"
zenohd="${FARE_ZENOHD:-$HOME/.cache/fare-tools/bin/zenohd}"
hz="${FARE_FLEET_HZ:-10}"
port="${FARE_FLEET_PORT:-7461}"
load_robots="${FARE_LOAD_ROBOTS:-500}"
load_rounds="${FARE_LOAD_ROUNDS:-3}"
for b in "$bin/robot-agent" "$bin/reasoner-service" "$bin/examples/fleet_load" "$zenohd"; do
  [ -x "$b" ] || { echo "$b not found (cargo build --workspace --bins --examples; FARE_ZENOHD)" >&2; exit 1; }
done
logs="$out/logs"
mkdir -p "$logs"
fleet=(in1:indoor:1 in2:indoor:2 in3:indoor:3 fo1:forest:1 fo2:forest:2 wa1:warehouse:1 wa2:warehouse:2 wa3:warehouse:3)

cfg="$out/client.json5"
cat >"$cfg" <<EOF
{ mode: "client", connect: { endpoints: ["tcp/127.0.0.1:$port"] }, scouting: { multicast: { enabled: false } } }
EOF

pids=()
cleanup() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap cleanup EXIT

"$zenohd" --no-multicast-scouting -l "tcp/127.0.0.1:$port" >"$logs/zenohd.log" 2>&1 &
pids+=($!)
for _ in $(seq 100); do (echo >"/dev/tcp/127.0.0.1/$port") 2>/dev/null && break; sleep 0.1; done

# Starts a reasoner logging to $logs/$1.{out,err}; sets $reasoner to its pid.
start_reasoner() {
  FARE_LOG=info "$bin/reasoner-service" --zenoh-config "$cfg" >"$logs/$1.out" 2>"$logs/$1.err" &
  reasoner=$!
  pids+=("$reasoner")
  for _ in $(seq 200); do grep -q "reasoner serving" "$logs/$1.err" && return; sleep 0.1; done
  echo "reasoner did not start, see $logs/$1.err" >&2
  exit 1
}
stop_reasoner() {
  kill -TERM "$reasoner"
  wait "$reasoner" || { echo "reasoner did not stop cleanly" >&2; exit 1; }
}
kib() { awk -v k="$1:" '$1 == k { print $2 }' "/proc/$reasoner/status"; }

# Runs one robot (id:world:seed) into $out/$2/<id>, in the background; its pid in $robot.
start_robot() {
  IFS=: read -r id world seed <<<"$1"
  FARE_LOG=warn "$bin/robot-agent" explore --quiet --world "$world" --size small --seed "$seed" \
    --reasoner remote --zenoh-config "$cfg" --robot-id "$id" --decision-hz "$hz" \
    --out "$out/$2/$id" >"$logs/$2-$id.log" 2>&1 &
  robot=$!
}

echo "== fleet: ${#fleet[@]} robots at $hz Hz, one reasoner"
start_reasoner reasoner-fleet
rss_start=$(kib VmRSS)
robots=()
for r in "${fleet[@]}"; do start_robot "$r" fleet; robots+=("$robot"); done
rss_peak_sampled=0
any_alive() { for p in "${robots[@]}"; do kill -0 "$p" 2>/dev/null && return 0; done; return 1; }
while any_alive; do
  r=$(kib VmRSS)
  [ "$r" -gt "$rss_peak_sampled" ] && rss_peak_sampled=$r
  sleep 0.2
done
for p in "${robots[@]}"; do wait "$p" || { echo "a fleet robot failed, see $logs" >&2; exit 1; }; done
hwm=$(kib VmHWM)
sleep 3
rss_after=$(kib VmRSS)
tracked_after=$(sed 's/\x1b\[[0-9;]*m//g' "$logs/reasoner-fleet.err" | grep -oE 'tracked=[0-9]+' | tail -1)
stop_reasoner
summary=$(grep '^reasoner-service: ' "$logs/reasoner-fleet.out")
latency=$(grep '^reasoner-service heuristic latency: ' "$logs/reasoner-fleet.out")

echo "== alone: each robot with a reasoner of its own"
start_reasoner reasoner-alone
for r in "${fleet[@]}"; do
  start_robot "$r" alone
  wait "$robot" || { echo "robot $r failed alone, see $logs" >&2; exit 1; }
done
stop_reasoner

echo "== load: $load_rounds rounds of $load_robots robots that come and go"
many="$out/many.toml"
printf 'max_robots = %s\n' "$load_robots" >"$many"
FARE_LOG=warn "$bin/reasoner-service" --zenoh-config "$cfg" --config "$many" \
  >"$logs/reasoner-load.out" 2>"$logs/reasoner-load.err" &
reasoner=$!
pids+=("$reasoner")
for _ in $(seq 200); do
  (echo >"/dev/tcp/127.0.0.1/$port") 2>/dev/null && [ -n "$(kib VmRSS)" ] && break
  sleep 0.1
done
sleep 1
"$bin/examples/fleet_load" --connect "tcp/127.0.0.1:$port" --pid "$reasoner" \
  --robots "$load_robots" --rounds "$load_rounds" | tee "$out/load.txt"
load_hwm=$(kib VmHWM)
stop_reasoner
load_summary=$(grep '^reasoner-service: ' "$logs/reasoner-load.out")
{
  echo
  echo "Robots that come and go (\`fleet_load\`, $load_rounds rounds of $load_robots new robot ids, max_robots = $load_robots): reasoner VmHWM $((load_hwm / 1024)) MiB; ${load_summary#reasoner-service: }."
  echo
  sed 's/^/    /' "$out/load.txt"
} >"$out/load.md"

python3 - "$out" "$hz" "$rss_start" "$rss_peak_sampled" "$hwm" "$rss_after" "$tracked_after" \
  "$summary" "$latency" "${fleet[@]}" <<'EOF'
import json, sys
out, hz, rss0, rss_peak, hwm, rss_after, tracked, summary, latency, *fleet = sys.argv[1:]
rows = []
for r in fleet:
    rid, world, seed = r.split(":")
    m = {k: json.load(open(f"{out}/{k}/{rid}/metrics.json")) for k in ("alone", "fleet")}
    rows.append((rid, world, seed, m["alone"], m["fleet"]))
with open(f"{out}/fleet.csv", "w") as f:
    f.write("robot,world,seed,distance_alone_m,distance_fleet_m,done_alone,done_fleet,paths_fleet\n")
    for rid, world, seed, a, b in rows:
        f.write(f"{rid},{world},{seed},{a['distance_m']:.1f},{b['distance_m']:.1f},"
                f"{a['done_reason']},{b['done_reason']},{b['paths_received']}\n")
mib = lambda k: f"{int(k) / 1024:.1f} MiB"
with open(f"{out}/table.md", "w") as f:
    f.write(f"# One reasoner, {len(rows)} robots\n\n`scripts/fleet-figures.sh` (FARE_FLEET_HZ={hz}), "
            "small worlds, remote reasoner (heuristic) through one zenohd on loopback.\n\n")
    f.write("| robot | world | seed | distance alone (m) | distance in the fleet (m) | change |\n")
    f.write("|---|---|---|---:|---:|---:|\n")
    for rid, world, seed, a, b in rows:
        da, db = a["distance_m"], b["distance_m"]
        f.write(f"| {rid} | {world} | {seed} | {da:.1f} | {db:.1f} | {100 * (db - da) / da:+.1f} % |\n")
    f.write(f"\nReasoner (fleet run): {summary.removeprefix('reasoner-service: ')}.\n\n"
            f"Heuristic answers, graph arrival to path publication: "
            f"{latency.removeprefix('reasoner-service heuristic latency: ')}.\n\n"
            f"Reasoner memory: VmRSS {mib(rss0)} serving none, {mib(rss_peak)} at most while "
            f"serving {len(rows)} (sampled every 0.2 s), VmHWM {mib(hwm)}; 3 s after the robots left "
            f"VmRSS {mib(rss_after)}, robots tracked: {tracked.removeprefix('tracked=')}.\n")
    f.write(open(f"{out}/load.md").read())
print(open(f"{out}/table.md").read())
EOF
