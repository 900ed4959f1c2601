"""A picture of the assembled model: components as boxes, bonds as edges labelled with their
effort and flow, signal links dashed (networkx for the graph and its layout, matplotlib to draw)."""
from __future__ import annotations

import networkx as nx
from matplotlib.figure import Figure

from .model.turbine import TurbineModel


def model_graph(model: TurbineModel) -> nx.MultiDiGraph:
    """Components and blocks as nodes; power bonds and signal links as edges."""
    g = nx.MultiDiGraph()
    for name in model.meta["components"]:
        g.add_node(name, kind="component")
    for name in model.meta["blocks"]:
        g.add_node(name, kind="block")
    g.add_node("inputs", kind="inputs")
    comps = {c for c in model.dae.components}
    for (a, b), signals in zip(model.meta["bonds"], model.meta["bond_signals"], strict=True):
        g.add_edge(a.split(".", 1)[0], b.split(".", 1)[0], kind="bond", label=signals)
    for src, dst in model.meta["links"]:
        s_comp = "inputs" if src.startswith("input:") else src.split(".", 1)[0]
        d_comp = dst.split(".", 1)[0]
        if s_comp != d_comp and (s_comp in g or s_comp in comps):
            g.add_edge(s_comp, d_comp, kind="link", label=src.split(".", 1)[-1] if "." in src else src)
    return g


def diagram_figure(model: TurbineModel) -> Figure:
    """Draw :func:`model_graph`; bonds solid (one label per pair of components), links dashed."""
    g = model_graph(model)
    simple = nx.Graph()
    simple.add_nodes_from(g.nodes(data=True))
    bond_labels: dict[tuple[str, str], list[str]] = {}
    link_pairs: set[tuple[str, str]] = set()
    for u, v, d in g.edges(data=True):
        key = tuple(sorted((u, v)))
        if d["kind"] == "bond":
            bond_labels.setdefault(key, []).append(d["label"])
        else:
            link_pairs.add(key)
        simple.add_edge(*key)
    pos = nx.kamada_kawai_layout(simple)
    fig = Figure(figsize=(13, 9), layout="constrained")
    ax = fig.add_subplot()
    colours = {"component": "#cfe2f3", "block": "#fde9c9", "inputs": "#e6e6e6"}
    nx.draw_networkx_edges(simple, pos, edgelist=list(link_pairs - set(bond_labels)), style="dashed", alpha=0.4, ax=ax)
    nx.draw_networkx_edges(simple, pos, edgelist=list(bond_labels), width=2.0, ax=ax)
    nx.draw_networkx_nodes(simple, pos, node_shape="s", node_size=2200,
                           node_color=[colours[simple.nodes[n]["kind"]] for n in simple.nodes], edgecolors="k", ax=ax)
    nx.draw_networkx_labels(simple, pos, font_size=8, ax=ax)
    short = {k: (v[0] if len(v) == 1 else f"{v[0]} (+{len(v) - 1})") for k, v in bond_labels.items()}
    nx.draw_networkx_edge_labels(simple, pos, edge_labels=short, font_size=6, ax=ax)
    ax.set_title(f"{model.dae.name}: {len(model.meta['components'])} components, {len(model.meta['bonds'])} bonds "
                 f"(solid, labelled effort / flow), signal links dashed; {model.dae.n_x} states")
    ax.axis("off")
    return fig
