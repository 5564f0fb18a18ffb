"""The knowledge graph as a terminal tree, Graphviz DOT, or a PNG drawn with matplotlib.

Drawing, in the spirit of the paper's figure: each food points (``is_required``)
at the combinations it needs; one arrow per alternative, labelled ``one of k``
when there are several, and each combination box lists its items (all needed).
Utensil combinations are blue, food combinations orange.
"""

from __future__ import annotations

from breakfast_cli.creativity.rules import KnowledgeGraph

KIND_COLOUR = {"utensils": "#cfe3ff", "foods": "#ffd9b0"}
FOOD_COLOUR = "#fff3b0"


def _alts(combos) -> str:
    return " or ".join("{" + ", ".join(c) + "}" for c in combos)


def to_tree(graph: KnowledgeGraph):
    """A rich Tree of the rules."""
    from rich.tree import Tree

    from breakfast_cli.base.text import plural

    root = Tree(f"[bold]knowledge graph[/bold] ({plural(len(graph.memory), 'taught breakfast')}, "
                f"{plural(len(graph.rules), 'food')})")
    for food, rule in graph.rules.items():
        node = root.add(f"[bold]{food}[/bold] [dim](in {plural(rule.support, 'breakfast')})[/dim]")
        for kind in ("utensils", "foods"):
            combos = getattr(rule, kind)
            if combos is None:
                node.add(f"{kind}: [dim]none required[/dim]")
            elif len(combos) == 1:
                node.add(f"{kind}: is_required {_alts(combos)}")
            else:
                node.add(f"{kind}: is_required one of {_alts(combos)}")
    return root


def _q(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: KnowledgeGraph) -> str:
    lines = [
        "digraph knowledge_graph {",
        "  rankdir=LR;",
        '  node [fontname="Helvetica", fontsize=11];',
        '  edge [fontname="Helvetica", fontsize=9];',
    ]
    for food, rule in graph.rules.items():
        lines.append(f"  {_q(food)} [shape=box, style=\"rounded,filled\", fillcolor={_q(FOOD_COLOUR)}];")
        for kind in ("utensils", "foods"):
            combos = getattr(rule, kind)
            if combos is None:
                continue
            for k, combo in enumerate(combos):
                node = f"{food}/{kind}/{k}"
                lines.append(
                    f"  {_q(node)} [shape=box, style=filled, fillcolor={_q(KIND_COLOUR[kind])}, "
                    f"label={_q(' + '.join(combo))}];"
                )
                label = "is_required" if len(combos) == 1 else f"is_required ({kind}: one of {len(combos)})"
                lines.append(f"  {_q(food)} -> {_q(node)} [label={_q(label)}];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def to_png(graph: KnowledgeGraph, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyBboxPatch

    blocks = []  # (food, [(kind, k, n_alts, combo), ...])
    for food, rule in graph.rules.items():
        alts = []
        for kind in ("utensils", "foods"):
            combos = getattr(rule, kind)
            for k, combo in enumerate(combos or ()):
                alts.append((kind, k, len(combos), combo))
        blocks.append((food, alts))
    rows = sum(max(1, len(a)) for _, a in blocks) or 1
    fig_h = max(2.5, 0.42 * rows + 1.2)
    fig, ax = plt.subplots(figsize=(9, fig_h))
    ax.set_xlim(0, 10)
    ax.set_ylim(-rows - 0.5, 1.2)
    ax.axis("off")
    y = 0.0

    def box(x, yc, w, text, colour):
        ax.add_patch(
            FancyBboxPatch((x, yc - 0.32), w, 0.64, boxstyle="round,pad=0.04", fc=colour, ec="#555555", lw=0.8)
        )
        ax.text(x + w / 2, yc, text, ha="center", va="center", fontsize=9)

    for food, alts in blocks:
        span = max(1, len(alts))
        yc_food = y - (span - 1) / 2
        box(0.3, yc_food, 2.2, food, FOOD_COLOUR)
        if not alts:
            ax.text(3.0, yc_food, "needs nothing", va="center", fontsize=8, color="#777777", style="italic")
        for i, (kind, k, n, combo) in enumerate(alts):
            yc = y - i
            box(5.6, yc, 4.0, " + ".join(combo), KIND_COLOUR[kind])
            ax.annotate("", xy=(5.55, yc), xytext=(2.55, yc_food), arrowprops=dict(arrowstyle="->", color="#444444", lw=0.8))
            label = f"{kind}" + (f" (one of {n})" if n > 1 else "")
            ax.text(4.05, (yc + yc_food) / 2 + 0.12, label, ha="center", fontsize=7, color="#333333")
        y -= span
    ax.text(
        0.3,
        0.9,
        f"is_required rules learned from {len(graph.memory)} taught breakfast{'s' if len(graph.memory) != 1 else ''} "
        "(blue: utensils, orange: foods; all items of a box are needed)",
        fontsize=9,
    )
    fig.tight_layout()
    from breakfast_cli.base.outputs import save_figure

    try:
        save_figure(fig, path, "--out", dpi=110, fmt="png")  # staged beside it, renamed when complete; exactly this name
    finally:
        plt.close(fig)
