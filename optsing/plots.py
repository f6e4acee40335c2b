"""Figures of results: the only module that imports matplotlib.

Figures are built on :class:`matplotlib.figure.Figure` directly (no ``pyplot``), so
that plotting touches no global state and needs no display. Each function takes
result objects and returns the figure; :func:`save` writes it.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

import numpy as np

if TYPE_CHECKING:  # matplotlib is imported with the first figure, not with optsing
    from matplotlib.figure import Figure

from . import progress
from .mechanism import Mechanism
from .simulate import SimulationResult
from .singularity import WorkspaceMap
from .robust import RobustCertificate
from .verify import Certificate, Verdict

__all__ = ["torque_figure", "nodes_figure", "workspace_figure", "profile_figure", "robustness_figure",
           "simulation_figure", "study_figure", "save_animation", "save"]

#: Line style of a certified trajectory, by verdict.
_VERDICT_STYLE = {Verdict.PASSABLE: "-", Verdict.NO_CROSSING: "-", Verdict.LIMITS_EXCEEDED: "--",
                  Verdict.NOT_PASSABLE: ":", Verdict.JOINT_RANGE_EXCEEDED: "-."}


def _figure(**options) -> "Figure":
    """A matplotlib Figure without pyplot (matplotlib imported here, on first use)."""
    from matplotlib.figure import Figure

    return Figure(**options)


def _canvas(figure: "Figure") -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)


def save(figure: Figure, path: str | Path, dpi: int = 130) -> None:
    """Write a figure (format from the file suffix)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(figure)
    figure.savefig(path, dpi=dpi)


def nodes_figure(certificate: Certificate, node_times: np.ndarray,
                 bounded_inside: Sequence[tuple[float, float]], rounds: Sequence[dict]) -> Figure:
    """Where the plan's nodes are and how it was refined, over the use of each limit.

    Top: ``|τ_i| / τ_max,i`` on the certificate's fine grid (1 is the limit), the nodes as
    ticks along the bottom (halved intervals show as denser ticks), the intervals bounded
    inside shaded. Bottom: the duration after each round of the certify-and-refine loop.

    Parameters
    ----------
    certificate : Certificate
        Of the returned plan, with a torque limit.
    node_times : ndarray
        s. Shape (K,).
    bounded_inside : sequence of (float, float)
        Time spans of the intervals with interior bounds, s.
    rounds : sequence of dict
        ``result.json``'s ``refinement`` entries.
    """
    fig = _figure(figsize=(9, 5.2), layout="constrained")
    top, bottom = fig.subplots(2, 1, height_ratios=(3, 1.3))
    motion, limit = certificate.motion, certificate.torque_limit
    for start, end in bounded_inside:
        top.axvspan(start, end, color="tab:orange", alpha=0.25, lw=0)
    for i in range(motion.tau.shape[1]):
        top.plot(motion.t, np.abs(motion.tau[:, i]) / limit[i], lw=1.0, label=f"τ {i + 1}")
    top.axhline(1.0, color="k", lw=0.8, ls="-.")
    top.plot(node_times, np.full(np.size(node_times), 0.02), "|", color="k", ms=7,
             transform=top.get_xaxis_transform(), label=f"{np.size(node_times)} nodes")
    top.set_xlabel("t (s)")
    top.set_ylabel("|τ| / τ_max")
    top.set_ylim(0.0, 1.1)
    top.legend(loc="lower center", ncol=4, fontsize=8)
    top.set_title("nodes, and the intervals bounded inside (shaded)")
    durations = [(r["round"], r["duration"]) for r in rounds if r["duration"] is not None]
    if durations:
        index, values = zip(*durations)
        bottom.plot(index, values, "o-", ms=4)
        for r in rounds:
            if r["duration"] is not None and r["verdict"] != "passable":
                bottom.plot([r["round"]], [r["duration"]], "x", color="tab:red", ms=7)
    bottom.set_xlabel("round (×: limits exceeded on the fine grid)")
    bottom.set_ylabel("duration (s)")
    return fig


def torque_figure(mechanism: Mechanism, certificates: Sequence[Certificate]) -> Figure:
    """Input efforts against time, one panel per drive, one line per trajectory.

    Each panel's vertical range is set by the certified peaks (which leave out the window of
    an unbounded crossing), so that a law whose torque grows without bound near the
    crossing shows as a spike leaving the panel (the paper's Fig. 5) while the
    bounded laws stay readable (Fig. 4). Crossings are marked; limits drawn.
    """
    n = mechanism.n
    fig = _figure(figsize=(9, 2.6 * n + 0.6), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    # Per drive: a robot's drives may differ in kind and size (N·m and N).
    tops = np.max([c.peak_torque for c in certificates], axis=0) if certificates else np.ones(n)
    for c in certificates:
        if c.torque_limit is not None:
            tops = np.maximum(tops, c.torque_limit)
    tops = np.where(tops > 0, 1.25 * tops, 1.0)
    for i, ax in enumerate(axes):
        top = float(tops[i])
        for c in certificates:
            style = _VERDICT_STYLE.get(c.verdict, "-")
            (line,) = ax.plot(c.motion.t, c.motion.tau[:, i], style, lw=1.4,
                              label=f"{c.name} ({c.verdict.value})")
            for report in c.crossings:
                ax.axvline(report.t, color=line.get_color(), lw=0.6, alpha=0.5)
                if report.bounded:
                    ax.plot([report.t], [report.torque_after[i]], "o", ms=3, color=line.get_color())
            if c.torque_limit is not None:
                for sign in (-1, 1):
                    ax.axhline(sign * c.torque_limit[i], color="0.3", lw=0.8, ls="-.")
        ax.set_ylim(-top, top)
        ax.set_ylabel(f"τ {mechanism.joint_coordinates[i]}")
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    axes[0].legend(loc="upper left", fontsize=8)
    fig.suptitle(f"{mechanism.name}: input efforts (vertical lines: Type-2 crossings)")
    return fig


def robustness_figure(mechanism: Mechanism, certificate: Certificate,
                      robustness: RobustCertificate) -> Figure:
    """The plan's efforts on the planner's model and their worst case over the box of model
    errors, one panel per drive, against the limits; at each crossing its margin.

    The band between ``|τ_i|`` and the worst case ``|τ_i| + Σ_j |∂τ_i/∂e_j| h_j`` is what the
    box can add. The windows around the crossings (where an error makes ``τ`` grow like
    ``k/|t − t_c|``) are left out; there the crossing's margin ρ says how much of the box
    the controller period absorbs.
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    n = mechanism.n
    fig = _figure(figsize=(9, 2.4 * n + 0.8), layout="constrained")
    axes = fig.subplots(n, 1, sharex=True, squeeze=False)[:, 0]
    t, nominal, worst = robustness.times, robustness.torques, robustness.worst_torques
    # One band per stretch between the crossings' windows.
    step = np.median(np.diff(t)) if t.size > 2 else np.inf
    pieces = np.split(np.arange(t.size), np.flatnonzero(np.diff(t) > 2 * step) + 1)
    for i, ax in enumerate(axes):
        for piece in pieces:
            ax.fill_between(t[piece], nominal[piece, i], worst[piece, i], color="tab:red",
                            alpha=0.25, lw=0)
            ax.plot(t[piece], nominal[piece, i], color="tab:blue", lw=1.2)
        if certificate.torque_limit is not None:
            ax.axhline(certificate.torque_limit[i], color="0.3", lw=0.8, ls="-.")
        for c in robustness.crossings:
            ax.axvline(c.t, color="tab:red", lw=0.8)
            if i == 0:
                shown = ("no margin (no limit, or insensitive)" if c.margin is None else "insensitive (margin ≫ 1)"
                         if c.margin > 1e6 else f"margin {c.margin:.3g}")
                ax.annotate(shown, (c.t, 1.0), xycoords=("data", "axes fraction"),
                            xytext=(3, -12), textcoords="offset points", fontsize=8,
                            color="tab:red")
        ax.set_ylabel(f"|τ {mechanism.joint_coordinates[i]}|")
        ax.set_ylim(bottom=0)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    handles = [Patch(color="tab:red", alpha=0.25, label="worst case over the box"),
               Line2D([], [], color="tab:blue", label="planner's model"),
               Line2D([], [], color="0.3", ls="-.", label="limit")]
    axes[0].legend(handles=handles, loc="upper right", fontsize=8)
    box = ", ".join(p.label() for p in robustness.uncertainty.parameters)
    verdict = "robust" if robustness.robust else "not robust"
    fig.suptitle(f"{mechanism.name}: efforts over the box ({box}): {verdict}", fontsize=10)
    return fig


def workspace_figure(
    mechanism: Mechanism,
    workspace: WorkspaceMap,
    paths: Sequence[tuple[str, np.ndarray]] = (),
    poses: Sequence[tuple[str, np.ndarray, np.ndarray]] = (),
) -> Figure:
    """The working mode's workspace: Type-1 and Type-2 loci, paths, the mechanism drawn.

    Parameters
    ----------
    mechanism : Mechanism
    workspace : WorkspaceMap
    paths : sequence of (label, points)
        Sampled paths in platform coordinates, each of shape (N, m).
    poses : sequence of (label, x, q)
        Poses at which to draw the mechanism's skeleton (e.g. start, crossing, end).
    """
    i, j = workspace.axes
    spatial = bool(poses) and any(line.shape[1] == 3 for line in mechanism.skeleton(*poses[0][1:]))
    fig = _figure(figsize=(13.0 if spatial else 7.5, 6.5), layout="constrained")
    if spatial:  # a spatial mechanism: also a side view of the poses drawn
        ax, ax_side = fig.subplots(1, 2, width_ratios=[1.15, 1.0])
        _side_view(ax_side, mechanism, poses)
    else:
        ax = fig.subplots()
    sign = np.where(workspace.reachable, np.sign(np.nan_to_num(workspace.det_A)), np.nan)
    ax.contourf(workspace.u, workspace.v, sign, levels=[-1.5, 0, 1.5], colors=["#dbe9f6", "#fbe3d6"])
    ax.contour(workspace.u, workspace.v, workspace.reachable.astype(float), levels=[0.5],
               colors="k", linewidths=1.2)
    det = np.where(workspace.reachable, workspace.det_A, np.nan)
    ax.contour(workspace.u, workspace.v, det, levels=[0.0], colors="crimson", linewidths=1.6)
    handles = [
        _proxy(ax, "k", "-", "Type-1 locus (edge of the working mode: det B = 0 or a leg at full reach)"),
        _proxy(ax, "crimson", "-", "Type-2 locus (det A = 0)"),
    ]
    for label, points in paths:
        (h,) = ax.plot(points[:, i], points[:, j], lw=2.0, label=label)
        handles.append(h)
    for k, (label, x, q) in enumerate(poses):
        shade = str(0.15 + 0.55 * k / max(1, len(poses) - 1))
        for line in mechanism.skeleton(x, q):
            ax.plot(line[:, i], line[:, j], "-o", color=shade, lw=1.2, ms=3)
        # Alternate above and below: key poses can be close (a crossing near the end).
        ax.annotate(label, (x[i], x[j]), textcoords="offset points",
                    xytext=(6, 6 if k % 2 == 0 else -12), fontsize=8)
    ax.set_aspect("equal")
    names = mechanism.platform_coordinates
    ax.set_xlabel(names[i])
    ax.set_ylabel(names[j])
    ax.legend(handles=handles, loc="lower left", fontsize=8)
    ax.set_title(f"{mechanism.name}: working mode "
                 f"{mechanism.working_mode.name if mechanism.working_mode else ''} "
                 "(shading: sign of det A)")
    return fig


def _side_view(ax, mechanism: Mechanism, poses) -> None:
    """The skeleton at the key poses seen from the side (x–z plane)."""
    for k, (label, x, q) in enumerate(poses):
        shade = str(0.15 + 0.55 * k / max(1, len(poses) - 1))
        for n, line in enumerate(mechanism.skeleton(x, q)):
            ax.plot(line[:, 0], line[:, -1], "-o", color=shade, lw=1.2, ms=3,
                    label=label if n == 0 else None)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("side view (x–z) at the key poses")


def profile_figure(mechanism: Mechanism, trajectory, certificate: Certificate) -> Figure:
    """The time law and the drives: ``s(t)``, ``ṡ(t)``, ``s̈(t)`` and the joint velocities.

    Parameters
    ----------
    mechanism : Mechanism
    trajectory : PathTrajectory
        A trajectory on a path (with ``path_parameter``).
    certificate : Certificate
        Its certificate (the fine grid and the crossings).
    """
    t = certificate.motion.t
    fig = _figure(figsize=(9, 8), layout="constrained")
    axes = fig.subplots(4, 1, sharex=True)
    labels = ["s", "ds/dt (1/s)", "d²s/dt² (1/s²)"]
    for order, (ax, label) in enumerate(zip(axes[:3], labels)):
        ax.plot(t, trajectory.path_parameter(t, order), lw=1.4)
        ax.set_ylabel(label)
    for i, name in enumerate(mechanism.joint_coordinates):
        axes[3].plot(t, certificate.motion.qd[:, i], lw=1.4, label=name)
    axes[3].set_ylabel("joint velocity")
    axes[3].legend(loc="upper left", fontsize=8)
    axes[3].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(alpha=0.3)
        for report in certificate.crossings:
            ax.axvline(report.t, color="crimson", lw=0.8, alpha=0.6)
    fig.suptitle(f"{mechanism.name}: {certificate.name}, {certificate.duration:.4g} s "
                 "(red: Type-2 crossing)")
    return fig


def _proxy(ax, color, style, label):
    (h,) = ax.plot([], [], color=color, ls=style, label=label)
    return h


def simulation_figure(mechanism: Mechanism, runs: Sequence[tuple[str, SimulationResult]],
                      workspace: WorkspaceMap | None = None) -> Figure:
    """Planned against simulated paths (over the loci if a map is given), deviation
    against time, and the torques applied.

    Parameters
    ----------
    mechanism : Mechanism
    runs : sequence of (label, SimulationResult)
    workspace : WorkspaceMap, optional
    """
    n = mechanism.n
    fig = _figure(figsize=(13, 2.2 * (n + 1) + 0.8), layout="constrained")
    grid = fig.add_gridspec(n + 1, 2)
    ax_path = fig.add_subplot(grid[:, 0])
    if workspace is not None:
        det = np.where(workspace.reachable, workspace.det_A, np.nan)
        ax_path.contour(workspace.u, workspace.v, det, levels=[0.0], colors="crimson",
                        linewidths=1.4)
        ax_path.contour(workspace.u, workspace.v, workspace.reachable.astype(float),
                        levels=[0.5], colors="k", linewidths=1.0)
    i, j = workspace.axes if workspace is not None else (0, 1 if mechanism.m > 1 else 0)
    first = runs[0][1]
    ax_path.plot(first.x_planned[:, i], first.x_planned[:, j], "k--", lw=1.5, label="planned")
    colors = {}
    for label, run in runs:
        verdict = {True: "success", False: "failure", None: ""}[run.success]
        (line,) = ax_path.plot(run.x[:, i], run.x[:, j], lw=1.4,
                               label=f"{label}: max dev {run.max_deviation * 1e3:.3g} mm {verdict}")
        colors[label] = line.get_color()
    every = np.vstack([first.x_planned] + [run.x for _, run in runs])
    span = np.ptp(every[:, [i, j]], axis=0).max()
    centre = 0.5 * (every[:, [i, j]].min(axis=0) + every[:, [i, j]].max(axis=0))
    ax_path.set_xlim(centre[0] - 0.65 * span, centre[0] + 0.65 * span)
    ax_path.set_ylim(centre[1] - 0.65 * span, centre[1] + 0.65 * span)
    ax_path.set_aspect("equal")
    ax_path.set_xlabel(mechanism.platform_coordinates[i])
    ax_path.set_ylabel(mechanism.platform_coordinates[j])
    ax_path.legend(fontsize=7, loc="lower left")
    ax_path.set_title("planned and simulated paths (red: Type-2 locus)")
    ax_dev = fig.add_subplot(grid[0, 1])
    for label, run in runs:
        deviation = np.linalg.norm((run.x - run.x_planned) * mechanism.coordinate_scale, axis=1)
        ax_dev.semilogy(run.t, np.maximum(deviation, 1e-12), color=colors[label], label=label)
    ax_dev.set_ylabel("deviation (m)")
    ax_dev.grid(alpha=0.3)
    for k in range(n):  # one panel per drive: drives may differ in kind and size
        ax_tau = fig.add_subplot(grid[k + 1, 1], sharex=ax_dev)
        for label, run in runs:
            ax_tau.step(run.t[:-1], run.tau_applied[:, k], where="post", lw=1.0,
                        color=colors[label])
        ax_tau.set_ylabel(f"applied τ {mechanism.joint_coordinates[k]}")
        ax_tau.grid(alpha=0.3)
    ax_tau.set_xlabel("t (s)")
    return fig


def save_animation(mechanism: Mechanism, run: SimulationResult, path: str | Path,
                   frames: int = 60, workspace: WorkspaceMap | None = None, fps: int = 15) -> None:
    """A GIF of the simulated mechanism (drawn by its skeleton) against the planned path.

    The figure is laid out and its still parts (the locus, the planned path) drawn once;
    each frame restores that background and draws only the moving artists (matplotlib's
    blitting), and Pillow writes the frames. Through ``FuncAnimation`` each frame drew the
    whole figure three times with its layout: 17 s for the 5R's 60 frames, now 0.4 s.
    """
    from PIL import Image

    fig = _figure(figsize=(5.5, 5), layout="constrained")
    _canvas(fig)
    ax = fig.subplots()
    if workspace is not None:
        det = np.where(workspace.reachable, workspace.det_A, np.nan)
        ax.contour(workspace.u, workspace.v, det, levels=[0.0], colors="crimson", linewidths=1.2)
    ax.plot(run.x_planned[:, 0], run.x_planned[:, 1], "k--", lw=1.0)
    index = np.linspace(0, run.t.size - 1, frames).astype(int)
    lines = [ax.plot([], [], "-o", color="tab:blue", lw=2, ms=4, animated=True)[0]
             for _ in mechanism.skeleton(run.x[0], run.configurations[0])]
    trace, = ax.plot([], [], color="tab:orange", lw=1.2, animated=True)
    points = np.vstack([np.vstack(mechanism.skeleton(run.x[k], run.configurations[k])) for k in index[::6]])
    ax.set_xlim(points[:, 0].min() - 0.05, points[:, 0].max() + 0.05)
    ax.set_ylim(points[:, 1].min() - 0.05, points[:, 1].max() + 0.05)
    ax.set_aspect("equal")
    title = ax.set_title("t = 0.00 s", animated=True)
    canvas = fig.canvas
    canvas.draw()  # the layout and the still parts, once
    fig.set_layout_engine("none")
    background = canvas.copy_from_bbox(fig.bbox)
    images = []
    with progress.task(f"animation {Path(path).name}", total=frames, unit="frame") as task:
        for k in index:
            canvas.restore_region(background)
            for line, polyline in zip(lines, mechanism.skeleton(run.x[k], run.configurations[k])):
                line.set_data(polyline[:, 0], polyline[:, 1])
            trace.set_data(run.x[: k + 1, 0], run.x[: k + 1, 1])
            title.set_text(f"t = {run.t[k]:.2f} s")
            for artist in (*lines, trace, title):
                fig.draw_artist(artist)
            width, height = canvas.get_width_height()
            frame = Image.frombuffer("RGBA", (width, height), bytes(canvas.buffer_rgba()),
                                     "raw", "RGBA", 0, 1).convert("RGB")
            images.append(frame)
            task.update()
    # One palette for every frame: the last frame's (it has every colour: the whole trace),
    # a few flat colours and their antialiasing, by the fast octree; mapping a frame onto a
    # given palette is 6× cheaper than choosing one per frame, and the colours do not flicker.
    palette = images[-1].quantize(colors=128, method=Image.Quantize.FASTOCTREE)
    frames = [image.quantize(palette=palette, dither=Image.Dither.NONE) for image in images]
    frames[0].save(str(path), save_all=True, append_images=frames[1:],
                   duration=int(round(1000 / fps)), loop=0)


#: Colours of the categories a study collects: verdicts, case statuses, booleans.
_CATEGORY_COLOURS = {
    Verdict.PASSABLE.value: "tab:green", Verdict.NO_CROSSING.value: "tab:blue",
    Verdict.LIMITS_EXCEEDED.value: "tab:orange", Verdict.NOT_PASSABLE.value: "tab:red",
    Verdict.JOINT_RANGE_EXCEEDED.value: "tab:purple", "ok": "tab:green", "failed": "tab:red",
    "rejected": "tab:brown", "timeout": "tab:gray", "crashed": "black", "pending": "0.85",
    "True": "tab:green", "False": "tab:red",
}


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def study_figure(axes: Sequence[str], outputs: Sequence[str], rows: Sequence[Mapping[str, Any]],
                 combine: str) -> Figure | None:
    """A study's collected outputs against its axes.

    One varying axis: each numeric output against it, a line, its points coloured by a
    categorical output (a verdict, a success flag) or else the case status. Two axes on a
    grid: a heat map per numeric output and a map of the category. Otherwise (samples,
    several zipped axes): histograms of the numeric outputs and counts of the category.
    Each panel is coloured by the category whose name shares the longest start with its
    output's (``robust_deviation`` by ``robust_success``), else the first. None when there
    is nothing to draw.
    """
    numeric = [c for c in outputs if all(_is_number(r[c]) for r in rows if r.get(c) is not None)
               and any(r.get(c) is not None for r in rows)][:6]
    categories = [c for c in outputs if c not in numeric
                  and all(isinstance(r.get(c), (str, bool, np.bool_)) for r in rows if r.get(c) is not None)
                  and any(r.get(c) is not None for r in rows)]
    category = categories[0] if categories else "status"
    varying = [a for a in axes if all(_is_number(r[a]) for r in rows) and len({r[a] for r in rows}) > 1]
    if not rows:
        return None
    labels_of = {c: [str(r.get(c)) if r.get(c) is not None else r["status"] for r in rows]
                 for c in (categories or ["status"])}
    labels = labels_of[category]
    kinds = list(dict.fromkeys(k for values in labels_of.values() for k in values))
    colours = {k: _CATEGORY_COLOURS.get(k, f"C{n % 10}") for n, k in enumerate(kinds)}
    if len(varying) == 2 and combine == "grid" and len(axes) == 2:
        return _study_maps(varying, numeric, category, rows, labels, colours)

    def colouring(column):  # the category of a panel, and its labels
        if column is None or len(labels_of) == 1:
            return category, labels
        best = max(labels_of, key=lambda c: len(os.path.commonprefix([c, column])))
        return best, labels_of[best]

    panels = numeric or [None]
    fig = _figure(figsize=(8, 2.4 * len(panels) + 0.8), layout="constrained")
    grid = fig.subplots(len(panels), 1, squeeze=False, sharex=len(varying) == 1)[:, 0]
    if len(varying) == 1:
        x_name = varying[0]
        x = np.array([r[x_name] for r in rows], float)
        order = np.argsort(x, kind="stable")
        for ax, column in zip(grid, panels):
            y = (np.array([np.nan if r.get(column) is None else r[column] for r in rows], float)
                 if column else np.zeros(len(rows)))
            if column:
                ax.plot(x[order], y[order], "-", color="0.5", lw=1.0)
                ax.set_ylabel(column)
            else:
                ax.set_yticks([])
            name, panel_labels = colouring(column)
            for kind in dict.fromkeys(panel_labels):
                mask = np.array([label == kind for label in panel_labels])
                ax.plot(x[mask], y[mask], "o", ms=5, color=colours[kind], label=kind)
            ax.legend(title=name, fontsize=8, loc="best")
            ax.grid(alpha=0.3)
        grid[-1].set_xlabel(x_name)
    else:
        for ax, column in zip(grid, panels):
            name, panel_labels = colouring(column)
            if column:
                edges = np.histogram_bin_edges(  # the same bins for every kind
                    [r[column] for r in rows if r.get(column) is not None],
                    bins=min(30, max(5, len(rows) // 5)))
                for kind in dict.fromkeys(panel_labels):
                    values = [r[column] for r, label in zip(rows, panel_labels)
                              if label == kind and r.get(column) is not None]
                    if values:
                        ax.hist(values, bins=edges, alpha=0.7, color=colours[kind], label=kind)
                ax.set_xlabel(column)
                ax.set_ylabel("cases")
                ax.legend(title=name, fontsize=8, loc="best")
            else:
                shown = list(dict.fromkeys(panel_labels))
                ax.bar(shown, [panel_labels.count(k) for k in shown], color=[colours[k] for k in shown])
                ax.set_ylabel("cases")
            ax.grid(alpha=0.3)
    fig.suptitle(f"study: {len(rows)} cases; " + "; ".join(
        f"{name}: " + ", ".join(f"{values.count(k)} {k}" for k in dict.fromkeys(values))
        for name, values in labels_of.items()), fontsize=10)
    return fig


def _study_maps(varying, numeric, category, rows, labels, colours) -> Figure:
    """Heat maps over a grid of two axes: each numeric output, then the category."""
    from matplotlib.colors import ListedColormap, LogNorm

    xs = sorted({r[varying[1]] for r in rows})
    ys = sorted({r[varying[0]] for r in rows})
    panels = [*numeric, category]
    fig = _figure(figsize=(5.2 * min(len(panels), 3), 4.2 * -(-len(panels) // 3)), layout="constrained")
    grid = fig.subplots(-(-len(panels) // 3), min(len(panels), 3), squeeze=False).ravel()
    kinds = list(colours)
    for ax, column in zip(grid, panels):
        values = np.full((len(ys), len(xs)), np.nan)
        for r, label in zip(rows, labels):
            i, j = ys.index(r[varying[0]]), xs.index(r[varying[1]])
            if column == category:
                values[i, j] = kinds.index(label)
            elif r.get(column) is not None:
                values[i, j] = r[column]
        extent = dict(shading="nearest")
        if column == category:
            cmap = ListedColormap([colours[k] for k in kinds])
            ax.pcolormesh(xs, ys, values, cmap=cmap, vmin=-0.5, vmax=len(kinds) - 0.5, **extent)
            for k in kinds:
                ax.plot([], [], "s", color=colours[k], label=k)
            ax.legend(title=category, fontsize=8, loc="upper right")
        else:
            finite = values[np.isfinite(values)]
            spread = finite.size and finite.min() > 0 and finite.max() > 30 * finite.min()
            norm = LogNorm() if spread else None  # a few huge values must not flatten the rest
            mesh = ax.pcolormesh(xs, ys, values, cmap="viridis", norm=norm, **extent)
            fig.colorbar(mesh, ax=ax, label=column)
        ax.set_xlabel(varying[1])
        ax.set_ylabel(varying[0])
        ax.set_title(column)
    for ax in grid[len(panels):]:
        ax.set_visible(False)
    return fig
