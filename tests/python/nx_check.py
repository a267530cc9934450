#!/usr/bin/env python3
"""Checks FARE's community detection against networkx (an independent implementation).

  nx_check.py check GRAPH_JSON...          graph.json files from `robot-agent graph`
  nx_check.py rgg ROBOT_AGENT N            N seeded random geometric graphs through
                                           `robot-agent communities`
  nx_check.py bench ROBOT_AGENT GRAPH_JSON [REPEAT]
                                           times our Louvain and networkx's on one graph

For every graph: networkx's modularity of our communities equals ours to 1e-9; the
per-community shares sum to the total; our Q is at least 0.99 x the best of five networkx
louvain_communities seeds; the communities partition the nodes. Exits 1 on any failure.
"""
import json
import subprocess
import sys
import tempfile
import time

import networkx as nx

TOL = 1e-9
SEEDS = range(5)


def check(name, nodes, edges, communities, modularity, community_q):
    g = nx.Graph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    sets = [set(c) for c in communities]
    covered = sorted(n for c in communities for n in c)
    assert covered == sorted(nodes), f"{name}: communities do not partition the nodes"
    q_nx = nx.community.modularity(g, sets)
    assert abs(q_nx - modularity) <= TOL, f"{name}: networkx Q {q_nx!r} != ours {modularity!r}"
    assert abs(sum(community_q) - modularity) <= TOL, f"{name}: shares sum {sum(community_q)!r} != Q {modularity!r}"
    m = g.number_of_edges()
    for c, q in zip(sets, community_q):
        inner = g.subgraph(c).number_of_edges()
        deg = sum(d for _, d in g.degree(c))
        want = inner / m - (deg / (2 * m)) ** 2
        assert abs(want - q) <= TOL, f"{name}: community share {q!r} != {want!r}"
    best = max(nx.community.modularity(g, nx.community.louvain_communities(g, seed=s)) for s in SEEDS)
    assert modularity >= 0.99 * best, f"{name}: our Q {modularity:.6f} < 0.99 x networkx best {best:.6f}"
    print(f"{name}: {g.number_of_nodes()} nodes, {m} edges, {len(sets)} communities, "
          f"Q {modularity:.6f} (networkx of ours {q_nx:.6f}, networkx Louvain best {best:.6f})")


def cmd_check(paths):
    for p in paths:
        with open(p) as f:
            d = json.load(f)
        check(f"{d['world']} seed {d['seed']}", [n["id"] for n in d["nodes"]], d["edges"],
              d["communities"], d["modularity"], d["community_q"])
        kept = d["kept"]
        qs = d["community_q"]
        ranked = sorted(range(len(qs)), key=lambda i: (-qs[i], i))
        assert kept == ranked[:len(kept)], f"{p}: kept {kept} is not the top-k by Q(c) {ranked}"


def run_ours(binary, nodes, edges, repeat=1):
    with tempfile.TemporaryDirectory() as tmp:
        src, out = f"{tmp}/g.json", f"{tmp}/c.json"
        with open(src, "w") as f:
            json.dump({"nodes": nodes, "edges": edges}, f)
        subprocess.run([binary, "--log", "warn", "communities", "--graph", src, "--out", out,
                        "--repeat", str(repeat)], check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            return json.load(f)


def cmd_rgg(binary, n):
    for seed in range(int(n)):
        size = 300 + 400 * seed
        g = nx.random_geometric_graph(size, radius=(8.0 / size) ** 0.5, seed=seed)
        nodes, edges = list(g.nodes), [list(e) for e in g.edges]
        r = run_ours(binary, nodes, edges)
        check(f"random geometric graph seed {seed}", nodes, edges, r["communities"], r["modularity"], r["community_q"])


def cmd_bench(binary, path, repeat="5"):
    repeat = int(repeat)
    with open(path) as f:
        d = json.load(f)
    nodes, edges = [n["id"] for n in d["nodes"]], d["edges"]
    ours = run_ours(binary, nodes, edges, repeat=repeat)
    g = nx.Graph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    t0 = time.perf_counter()
    for s in range(repeat):
        nx_comms = nx.community.louvain_communities(g, seed=s)
    nx_ms = (time.perf_counter() - t0) * 1e3 / repeat
    print(f"{d['world']} {len(nodes)} nodes {len(edges)} edges: ours {ours['louvain_ms_mean']:.2f} ms "
          f"(Q {ours['modularity']:.4f}), networkx {nx_ms:.1f} ms (Q {nx.community.modularity(g, nx_comms):.4f}), "
          f"networkx / ours = {nx_ms / ours['louvain_ms_mean']:.1f}x (mean of {repeat} each)")


def main(argv):
    if len(argv) < 2 or argv[1] not in ("check", "rgg", "bench"):
        print(__doc__)
        return 2
    try:
        {"check": lambda: cmd_check(argv[2:]), "rgg": lambda: cmd_rgg(*argv[2:4]),
         "bench": lambda: cmd_bench(*argv[2:5])}[argv[1]]()
    except AssertionError as e:
        print(f"FAILED: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
