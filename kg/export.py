"""A picture of the TRKG (or of one scene's subgraph) with networkx + matplotlib."""

from __future__ import annotations

from pathlib import Path

from road_runtime import atomic

COLOURS = {"Scene": "#4C72B0", "Standard": "#DD8452", "Information": "#55A868", "Article": "#C44E52",
           "Regulation": "#8172B3"}
LAYER = {"Scene": 0, "Standard": 1, "Information": 2, "Article": 2, "Regulation": 3}


def export_png(nodes: list[dict], edges: list[dict], path: Path, title: str) -> Path:
    import matplotlib

    matplotlib.use("Agg")  # files only, no display
    import matplotlib.pyplot as plt
    import networkx as nx

    graph = nx.DiGraph()
    for node in nodes:
        graph.add_node(node["id"], label=node["label"])
    for edge in edges:
        if edge["src"] in graph and edge["dst"] in graph:
            graph.add_edge(edge["src"], edge["dst"], type=edge["type"])
    small = graph.number_of_nodes() <= 60
    if small:
        for node_id, attrs in graph.nodes(data=True):
            attrs["layer"] = LAYER.get(attrs["label"], 3)
        positions = nx.multipartite_layout(graph, subset_key="layer", align="vertical")
    else:
        positions = nx.spring_layout(graph, seed=7, k=0.35)  # seeded: the same picture every time
    figure, axes = plt.subplots(figsize=(16, 11) if small else (22, 22))
    for label, colour in COLOURS.items():
        members = [n for n, a in graph.nodes(data=True) if a["label"] == label]
        nx.draw_networkx_nodes(graph, positions, nodelist=members, node_color=colour, ax=axes,
                               node_size=900 if small else 40, label=f"{label} ({len(members)})")
    nx.draw_networkx_edges(graph, positions, ax=axes, arrows=small, alpha=0.5 if small else 0.15,
                           width=1.0 if small else 0.4, arrowsize=10)
    if small:
        nx.draw_networkx_labels(graph, positions, ax=axes, font_size=7)
        nx.draw_networkx_edge_labels(graph, positions, ax=axes, font_size=6,
                                     edge_labels={(u, v): a["type"] for u, v, a in graph.edges(data=True)})
    axes.set_title(title)
    axes.legend(loc="lower left", fontsize=9)
    axes.axis("off")
    path = atomic.write_figure(figure, path, dpi=110, bbox_inches="tight")
    plt.close(figure)
    return path
