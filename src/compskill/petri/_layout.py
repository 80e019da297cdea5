"""A layered layout of a Petri net for drawings (PNG, PNML graphics): no Graphviz needed.

Layers come from a breadth-first search over the bipartite graph place -> transition -> place,
starting at the initially marked places (layer 0); nodes not reached get layers after the
deepest one, from a new search. Terminal places go to the last place layer. Within a layer,
nodes keep their first-visit order and are centred vertically.
"""

from __future__ import annotations

from collections import deque

from compskill.petri.apn import AdaptivePetriNet

Node = tuple[str, str]  # ("place" | "transition", name)


def _successors(net: AdaptivePetriNet, node: Node) -> list[Node]:
    kind, name = node
    if kind == "place":
        i = net.place_index(name)
        return [("transition", t) for j, t in enumerate(net.transitions) if net.pre[i, j]]
    return [("place", p) for p in net.outputs(name)]


def layers(net: AdaptivePetriNet) -> dict[Node, int]:
    """Layer index of every place and transition."""
    layer: dict[Node, int] = {}
    marked = [("place", p) for p, m in zip(net.places, net.initial_marking, strict=True) if m > 0]
    all_nodes = [("place", p) for p in net.places] + [("transition", t) for t in net.transitions]
    starts = marked or all_nodes[:1]
    base = 0
    while True:
        queue = deque(n for n in starts if n not in layer)
        for n in queue:
            layer[n] = base
        while queue:
            n = queue.popleft()
            for s in _successors(net, n):
                if s not in layer:
                    layer[s] = layer[n] + 1
                    queue.append(s)
        rest = [n for n in all_nodes if n not in layer]
        if not rest:
            break
        base = max(layer.values()) + 1
        starts = rest[:1]
    terminal = [("place", p) for p in net.places if net.place_info(p).role != "normal"]
    if terminal:
        last = max(v for (k, _), v in layer.items() if k == "place")
        for n in terminal:
            layer[n] = max(last, layer[n])
    return layer


def _predecessors(net: AdaptivePetriNet, node: Node) -> list[Node]:
    kind, name = node
    if kind == "transition":
        return [("place", p) for p in net.inputs(name)]
    j_in = [t for t in net.transitions if name in net.outputs(t)]
    return [("transition", t) for t in j_in]


def positions(
    net: AdaptivePetriNet, dx: float = 2.0, dy: float = 1.5
) -> dict[Node, tuple[float, float]]:
    """(x, y) of every node: x grows with the layer, y spreads the nodes of one layer.

    Within a layer, nodes are ordered by the mean height of their already placed predecessors
    (one barycentre sweep, which removes most crossings), first-visit order breaking ties.
    """
    lay = layers(net)
    by_layer: dict[int, list[Node]] = {}
    for n, k in lay.items():
        by_layer.setdefault(k, []).append(n)
    pos: dict[Node, tuple[float, float]] = {}
    for k in sorted(by_layer):
        first = {n: r for r, n in enumerate(by_layer[k])}

        def key(n: Node, first: dict[Node, int] = first) -> tuple[float, int]:
            ys = [pos[p][1] for p in _predecessors(net, n) if p in pos]
            return (-(sum(ys) / len(ys)) if ys else 0.0, first[n])

        nodes = sorted(by_layer[k], key=key)
        for r, n in enumerate(nodes):
            pos[n] = (k * dx, ((len(nodes) - 1) / 2 - r) * dy)
    return pos
