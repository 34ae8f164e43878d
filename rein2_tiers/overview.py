"""See a hierarchy before running it: per-node weights, subset sizes and the cost of a meta-step."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import networkx as nx

from rein2_tiers.config.schema import NodeConfig, RunConfig
from rein2_tiers.evaluation import screened
from rein2_tiers.evaluation.serial import SerialBackend
from rein2_tiers.hierarchy import children, is_leaf, learning_nodes, roots, tier, tiers
from rein2_tiers.wiring import System, build_system

# Box colours (fill, edge) by role, so a frozen middle node stands out in the drawing.
_COLOURS = {"agent": ("#e8f0fe", "#4a6fa5"), "fixed": ("#eeeeee", "#888888"), "leaf": ("#e6f4ea", "#3c8d5a")}


def _max_episode_steps(env_id: str) -> int | None:
    return gym.spec(env_id).max_episode_steps


def leaf_cost(system: System, leaf: str) -> int | None:
    """Upper bound of inner steps to score one generated agent of ``leaf`` (N full episodes)."""
    env = screened(system.graph.nodes[leaf]["config"].env, system.cfg.evaluation)
    limit = env.kwargs.get("max_episode_steps") or _max_episode_steps(env.id)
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


def role(graph: nx.DiGraph, node: str) -> str:
    """``agent`` (learns in the factory), ``fixed`` (trainable: false middle node) or ``leaf``."""
    if is_leaf(graph, node):
        return "leaf"
    return "agent" if node in learning_nodes(graph) else "fixed"


def _written(system: System, node: str) -> int:
    """How many of the node's weights its parent writes (0 for a root)."""
    parents = list(system.graph.predecessors(node))
    return system.subsets[(parents[0], node)].size if parents else 0


def _controls(system: System, node: str) -> int:
    """How many weights the node writes in its children: the size of its action."""
    return sum(system.subsets[(node, c)].size for c in children(system.graph, node))


def _count(value: int | None) -> str:
    return "?" if value is None else f"{value:,}"


def _table(system: System, costs: dict[str, tuple[int | None, int | None]]) -> list[str]:
    graph = system.graph
    width = max(6, *(len(n) for n in graph.nodes)) + 2
    configs: list[NodeConfig] = [graph.nodes[n]["config"] for n in graph.nodes]
    env_width = max(5, *(len(c.env.id) for c in configs if c.env)) + 2
    lines = [
        f"{'node':<{width}}{'tier':>4}  {'role':<6}{'algo':<6}{'env':<{env_width}}{'weights':>9}"
        f"{'written':>9}{'controls':>9}{'steps/meta-step':>17}{'if nested':>12}"
    ]
    for node in sorted(graph.nodes, key=lambda n: (-tier(graph, n), n)):
        ncfg = graph.nodes[node]["config"]
        env = ncfg.env.id if ncfg.env else "-"
        factory, nested = costs[node]
        lines.append(
            f"{node:<{width}}{tier(graph, node):>4}  {role(graph, node):<6}{ncfg.learner.algo:<6}"
            f"{env:<{env_width}}{system.learners[node].n_weights:>9,}{_written(system, node):>9,}"
            f"{_controls(system, node):>9,}{_count(factory):>17}{_count(nested):>12}"
        )
    return lines


def describe(cfg: RunConfig) -> str:
    """The text ``rein2 validate`` prints: one row per node, then the cost of a factory meta-step."""
    system = build_system(cfg, SerialBackend())
    graph, costs = system.graph, node_costs(system)
    top = roots(graph)
    # One learning node trains on its own outer env, where meta children are scored by rollout.
    alone = len(learning_nodes(graph)) == 1
    per_step = [costs[r][1 if alone else 0] for r in top]
    total = None if None in per_step else sum(per_step)  # type: ignore[arg-type]
    run_total = None if total is None else total * cfg.train.meta_steps
    horizon = min(graph.nodes[r]["config"].outer.horizon for r in top)
    lines = [
        f"config OK: {cfg.name}, seed {cfg.seed}, {graph.number_of_nodes()} nodes, "
        f"backend {cfg.evaluation.backend}, N = {cfg.evaluation.episodes}",
        *_table(system, costs),
        f"factory: agents {', '.join(learning_nodes(graph))}; episode = {horizon} meta-steps; "
        f"one meta-step costs at most {_count(total)} inner-env steps"
        f"{' (its meta children rolled out)' if alone and tiers(graph)[2:] else ''} "
        f"({cfg.train.meta_steps:,} meta-steps: at most {_count(run_total)})",
        "role: agent = learns with its own algorithm, fixed = trainable: false (acts with the weights "
        "its parent writes), leaf = generated and scored, never trained",
        "weights: acting weights of the node; written: how many of them its parent writes; "
        "controls: how many it writes in its children (its action size)",
        "steps/meta-step: upper bound of inner-env steps per meta-step (N full-length episodes per leaf "
        "of its subtree); if nested: when the node is scored on its own by a recursive rollout; "
        "re-checks of new best agents come on top",
    ]
    system.close()
    return "\n".join(lines)


def _labels(system: System) -> tuple[dict[str, str], dict[tuple[str, str], str]]:
    """Box text per node and edge text (strategy and subset size) per edge."""
    graph = system.graph
    nodes = {}
    for node in graph.nodes:
        ncfg = graph.nodes[node]["config"]
        head = f"{ncfg.learner.algo.upper()} · tier {tier(graph, node)} · {role(graph, node)}"
        if ncfg.env is not None:
            body = f"{ncfg.env.id}\n{system.learners[node].n_weights:,} weights"
        else:
            body = f"{system.learners[node].n_weights:,} weights\nwrites {_controls(system, node):,} below"
        nodes[node] = f"{node}\n{head}\n{body}"
    edges = {
        (u, v): f"{data['config'].strategy.name}: {system.subsets[(u, v)].size:,}"
        for u, v, data in graph.edges(data=True)
    }
    return nodes, edges


def _write_dot(
    graph: nx.DiGraph, nodes: dict[str, str], edges: dict[tuple[str, str], str], output: Path
) -> None:
    lines = ["digraph rein2 {", "  rankdir=TB;", '  node [shape=box, style="rounded,filled"];']
    for n in graph.nodes:
        fill, line = _COLOURS[role(graph, n)]
        label = nodes[n].replace("\n", "\\n")
        lines.append(f'  "{n}" [label="{label}", fillcolor="{fill}", color="{line}"];')
    lines += [f'  "{u}" -> "{v}" [label="{edges[(u, v)]}"];' for u, v in graph.edges]
    output.write_text("\n".join([*lines, "}"]) + "\n")


def draw(cfg: RunConfig, output: str | Path) -> None:
    """Draw the hierarchy as PNG/SVG/PDF (matplotlib) or DOT (text), parents above their children."""
    system = build_system(cfg, SerialBackend())
    graph = system.graph
    nodes, edges = _labels(system)
    costs = node_costs(system)
    per_step = [costs[r][0] for r in roots(graph)]
    total = None if None in per_step else sum(per_step)  # type: ignore[arg-type]
    title = (  # two short lines: one long line is wider than a small hierarchy's figure
        f"{cfg.name}: {graph.number_of_nodes()} nodes, N = {cfg.evaluation.episodes}\n"
        f"at most {_count(total)} inner-env steps per meta-step"
    )
    system.close()
    output = Path(output)
    if output.suffix == ".dot":
        _write_dot(graph, nodes, edges, output)
        return
    _draw_matplotlib(graph, nodes, edges, title, output)


def _draw_matplotlib(
    graph: nx.DiGraph, nodes: dict[str, str], edges: dict[tuple[str, str], str], title: str, output: Path
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pos = tree_positions(graph)
    width = 1 + max(x for x, _ in pos.values())
    height = 1 + max(y for _, y in pos.values())
    fig, ax = plt.subplots(figsize=(max(5.0, 2.8 * width), 1.3 + 2.0 * height))
    nx.draw_networkx_edges(graph, pos, ax=ax, arrows=True, arrowsize=14, node_size=5200, edge_color="#555555")
    nx.draw_networkx_edge_labels(
        graph,
        pos,
        edges,
        ax=ax,
        font_size=7,
        label_pos=0.5,
        rotate=False,
        bbox={"boxstyle": "round", "fc": "white", "ec": "none", "alpha": 0.9},
    )
    for role_name, (fill, line) in _COLOURS.items():
        members = {n: nodes[n] for n in graph.nodes if role(graph, n) == role_name}
        nx.draw_networkx_labels(
            graph,
            pos,
            members,
            ax=ax,
            font_size=8,
            bbox={"boxstyle": "round,pad=0.4", "fc": fill, "ec": line},
        )
    ax.set_title(title, fontsize=10)
    ax.set_xlim(-0.6, width - 0.4)
    ax.set_ylim(-0.6, height - 0.4)
    ax.set_axis_off()
    fig.tight_layout()
    fig.savefig(output, dpi=120, bbox_inches="tight", pad_inches=0.2)  # nothing drawn is cut off
    plt.close(fig)


def tree_positions(graph: nx.DiGraph) -> dict[str, tuple[float, float]]:
    """A tidy tree layout: leaves side by side in config order, each parent centred over its children.

    y is the tier, so every tier is one row; x never puts a child far from its parent,
    which the per-tier layout did as soon as a node had several children.
    """
    pos: dict[str, tuple[float, float]] = {}
    next_x = [0.0]

    def place(node: str) -> float:
        kids = children(graph, node)
        if not kids:
            x = next_x[0]
            next_x[0] += 1.0
        else:
            xs = [place(c) for c in kids]
            x = (min(xs) + max(xs)) / 2
        pos[node] = (x, float(tier(graph, node)))
        return x

    for root in roots(graph):
        place(root)
    return pos
