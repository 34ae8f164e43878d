"""See a hierarchy before running it: per-node weights, subset sizes and the cost of a meta-step."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import networkx as nx

from rein2_tiers.config.schema import RunConfig
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.hierarchy import children, is_leaf, tier
from rein2_tiers.system import System, build_system


def _max_episode_steps(env_id: str) -> int | None:
    return gym.spec(env_id).max_episode_steps


def leaf_cost(system: System, leaf: str) -> int | None:
    """Upper bound of inner steps to score one generated agent of ``leaf`` (N full episodes)."""
    cfg = system.graph.nodes[leaf]["config"]
    limit = cfg.env.kwargs.get("max_episode_steps") or _max_episode_steps(cfg.env.id)
    return None if limit is None else system.cfg.evaluation.episodes * int(limit)


def node_costs(system: System) -> dict[str, tuple[int | None, int | None]]:
    """Per node: (inner steps per meta-step in the factory, when scored by recursive rollout).

    In the factory every leaf is scored once per step, so a node's cost is the sum over its
    subtree; a meta-learner scored on its own (outer env of its parent, out of the factory)
    runs ``horizon`` of its own meta-steps, so that cost multiplies with every tier.
    """
    graph = system.graph
    out: dict[str, tuple[int | None, int | None]] = {}
    for node in sorted(graph.nodes, key=lambda n: tier(graph, n)):
        if is_leaf(graph, node):
            c = leaf_cost(system, node)
            out[node] = (c, c)
            continue
        factory, recursive = 0, 0
        for child in children(graph, node):
            f, r = out[child]
            if f is None or r is None:
                factory = recursive = None  # type: ignore[assignment]
                break
            factory += f
            recursive += r * (1 if is_leaf(graph, child) else graph.nodes[child]["config"].outer.horizon)
        out[node] = (factory, recursive)
    return out


def describe(cfg: RunConfig) -> str:
    """The text ``rein2 validate`` prints."""
    system = build_system(cfg, SerialBackend())
    graph, costs = system.graph, node_costs(system)
    lines = [f"config OK: {cfg.name}, seed {cfg.seed}, {graph.number_of_nodes()} nodes, "
             f"backend {cfg.evaluation.backend}, N = {cfg.evaluation.episodes}"]
    header = f"{'node':<14}{'tier':>5}  {'algo':<5}{'env':<16}{'weights':>9}{'written':>9}{'controls':>9}"
    header += f"{'steps/meta-step':>17}{'if nested':>12}"
    lines.append(header)
    for node in sorted(graph.nodes, key=lambda n: (-tier(graph, n), n)):
        ncfg = graph.nodes[node]["config"]
        learner = system.learners[node]
        parents = list(graph.predecessors(node))
        written = len(system.subsets[(parents[0], node)]) if parents else 0
        controls = sum(len(system.subsets[(node, c)]) for c in children(graph, node))
        env = ncfg.env.id if ncfg.env else "-"
        f, r = costs[node]
        fs, rs = (f"{f:,}" if f is not None else "?"), (f"{r:,}" if r is not None else "?")
        lines.append(f"{node:<14}{tier(graph, node):>5}  {ncfg.learner.algo:<5}{env:<16}{learner.n_weights:>9,}"
                     f"{written:>9,}{controls:>9,}{fs:>17}{rs:>12}")
    lines.append("weights: acting weights of the node; written: how many of them its parent writes; "
                 "controls: how many it writes in its children")
    lines.append("steps/meta-step: upper bound of inner-env steps per meta-step (N full-length episodes per leaf); "
                 "if nested: when the node is scored on its own by a recursive rollout")
    system.close()
    return "\n".join(lines)


def draw(cfg: RunConfig, output: str | Path) -> None:
    """Draw the hierarchy as PNG/SVG/PDF (matplotlib) or DOT (text)."""
    system = build_system(cfg, SerialBackend())
    graph = system.graph
    labels = {}
    for node in graph.nodes:
        ncfg = graph.nodes[node]["config"]
        parents = list(graph.predecessors(node))
        subset = len(system.subsets[(parents[0], node)]) if parents else 0
        env = f"\n{ncfg.env.id}" if ncfg.env else ""
        labels[node] = (f"{node}\n{ncfg.learner.algo.upper()} tier {tier(graph, node)}{env}\n"
                        f"{system.learners[node].n_weights:,} w, {subset:,} written")
    system.close()
    output = Path(output)
    if output.suffix == ".dot":
        lines = ["digraph rein2 {", "  rankdir=TB;", "  node [shape=box];"]
        lines += [f'  "{n}" [label="{labels[n]}"];'.replace("\n", "\\n") for n in graph.nodes]
        lines += [f'  "{u}" -> "{v}";' for u, v in graph.edges]
        output.write_text("\n".join(lines + ["}"]) + "\n")
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pos = _layered_positions(graph)
    fig, ax = plt.subplots(figsize=(max(4, 2.6 * max(1, len(graph) // 2)), 2.2 * (1 + max(
        tier(graph, n) for n in graph.nodes))))
    nx.draw_networkx_edges(graph, pos, ax=ax, arrows=True, arrowsize=15, node_size=4000)
    nx.draw_networkx_labels(graph, pos, labels, ax=ax, font_size=8,
                            bbox={"boxstyle": "round", "fc": "#e8f0fe", "ec": "#4a6fa5"})
    ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(output, dpi=120)
    plt.close(fig)


def _layered_positions(graph: nx.DiGraph) -> dict[str, tuple[float, float]]:
    by_tier: dict[int, list[str]] = {}
    for node in graph.nodes:
        by_tier.setdefault(tier(graph, node), []).append(node)
    pos = {}
    for t, nodes in by_tier.items():
        for i, node in enumerate(nodes):
            pos[node] = (i - (len(nodes) - 1) / 2, float(t))
    return pos
