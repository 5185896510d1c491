"""Figures of a gait recording: elevation-angle loops with their plane, angles over the cycle.

Every function returns a matplotlib ``Figure`` (so tests and notebooks can look
inside it); :func:`save_figure` writes it as PNG and SVG atomically. Colours
follow the paper: heel strikes blue, toe offs red, the least-squares plane
yellow; in per-leg plots the left leg is red and the right leg blue.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
# Text stays text in SVG: editable in a paper's figure, and much faster to write.
matplotlib.rcParams["svg.fonttype"] = "none"
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from planargait.atomic import atomic_path  # noqa: E402
from planargait.gait.angles import LEG_NAMES, SEGMENT_NAMES  # noqa: E402
from planargait.gait.kinematics import (  # noqa: E402
    WAVEFORM_POINTS,
    KinematicReference,
    ankle_angle_deg,
    cycle_waveforms,
    knee_flexion_deg,
)
from planargait.gait.plane import fit_plane  # noqa: E402
from planargait.gait.recording import GaitRecording  # noqa: E402
from planargait.gait.report import GaitReport, cycle_spans  # noqa: E402

HEEL_STRIKE_COLOR = "tab:blue"
TOE_OFF_COLOR = "tab:red"
PLANE_COLOR = "gold"
LEG_COLORS = {"left": "tab:red", "right": "tab:blue"}
CYCLE_POINTS = WAVEFORM_POINTS
PNG_DPI = 120  # screen and report resolution; the SVG twin is for print


def save_figure(figure: Figure, stem: str | Path, formats: tuple[str, ...] = ("png", "svg")) -> list[Path]:
    """Save ``figure`` as ``stem.png`` and ``stem.svg`` (atomic writes), then close it."""
    paths = []
    for fmt in formats:
        path = Path(f"{stem}.{fmt}")
        # No date and fixed ids in an SVG: a figure redrawn from the same records is the same file.
        metadata = {"Date": None} if fmt == "svg" else None
        with atomic_path(path) as tmp, plt.rc_context({"svg.hashsalt": "planargait"}):
            # Layouts are set when the figure is built; bbox_inches="tight" would draw it twice.
            figure.savefig(tmp, format=fmt, dpi=PNG_DPI, metadata=metadata)
        paths.append(path)
    plt.close(figure)
    return paths


def _leg_samples(recording: GaitRecording, report: GaitReport, leg: int) -> tuple[np.ndarray, np.ndarray]:
    """Angles of the analysed cycles and a mask of the steps they cover."""
    basis = report.legs[LEG_NAMES[leg]].cycle_basis
    mask = np.zeros(recording.steps, dtype=bool)
    for start, end in cycle_spans(recording, leg, basis):
        mask[start : end + 1 if end < recording.steps else end] = True
    return recording.elevation_deg[:, leg], mask


def elevation_loop_figure(
    recording: GaitRecording,
    report: GaitReport,
    title: str | None = None,
    reference: tuple[GaitRecording, GaitReport] | None = None,
) -> Figure:
    """The paper's Figs. 5/7: each leg's 3-D loop and its plane, seen edge-on and from above.

    With ``reference`` (e.g. a bundled human trial) that loop is drawn in grey in
    the same axes, so the two gaits' planes and shapes can be compared directly.
    """
    figure = plt.figure(figsize=(9, 9))
    for leg, name in enumerate(LEG_NAMES):
        angles, mask = _leg_samples(recording, report, leg)
        used = mask & np.isfinite(angles).all(axis=1)
        plane = fit_plane(angles[used])
        extent = angles[used]
        if reference is not None:
            ref_angles, ref_mask = _leg_samples(reference[0], reference[1], leg)
            ref_used = ref_mask & np.isfinite(ref_angles).all(axis=1)
            extent = np.vstack([extent, ref_angles[ref_used]])
        for column, view in enumerate(("edge-on", "from above")):
            axes = figure.add_subplot(2, 2, 2 * leg + column + 1, projection="3d")
            _draw_loop(axes, angles, used, recording, leg, plane)
            if reference is not None:
                loop = np.where(ref_used[:, None], ref_angles, np.nan)
                axes.plot(loop[:, 0], loop[:, 1], loop[:, 2], color="0.6", lw=1.0, ls="--", gid="reference_loop")
            _set_view(axes, extent, plane, view, main_direction_data=angles[used])
            axes.set_title(f"{name} leg, {view}\nPV3 {report.legs[name].pv[2]:.2f} %", fontsize=10)
    handles = [
        plt.Line2D([], [], color="0.3", label="elevation angles"),
        *([plt.Line2D([], [], color="0.6", ls="--", label="human (bundled trial)")] if reference is not None else []),
        plt.Line2D([], [], color=HEEL_STRIKE_COLOR, marker="o", ls="", label="heel strike"),
        plt.Line2D([], [], color=TOE_OFF_COLOR, marker="o", ls="", label="toe off"),
        plt.Rectangle((0, 0), 1, 1, color=PLANE_COLOR, alpha=0.4, label="least-squares plane"),
    ]
    figure.legend(handles=handles, loc="lower center", bbox_to_anchor=(0.5, 0.02), ncol=len(handles), frameon=False)
    figure.suptitle(title or f"Planar covariation: {Path(report.source).name}")
    figure.subplots_adjust(left=0.0, right=1.0, top=0.9, bottom=0.1, wspace=0.0, hspace=0.22)
    _credit(figure, recording.attribution, reference[0].attribution if reference is not None else None)
    return figure


def _credit(figure: Figure, *lines: str | None) -> None:
    """Print the data's attribution (a CC BY requirement) at the foot of the figure."""
    text = "; ".join(dict.fromkeys(line for line in lines if line))
    if text:
        figure.text(0.5, 0.005, text, ha="center", va="bottom", fontsize=7, color="0.4", gid="attribution")


def _draw_loop(axes, angles: np.ndarray, used: np.ndarray, recording: GaitRecording, leg: int, plane) -> None:
    loop = np.where(used[:, None], angles, np.nan)
    axes.plot(loop[:, 0], loop[:, 1], loop[:, 2], color="0.3", lw=1.0, gid="loop")
    for events, color, gid in (
        (recording.heel_strike[:, leg], HEEL_STRIKE_COLOR, "heel_strike"),
        (recording.toe_off[:, leg], TOE_OFF_COLOR, "toe_off"),
    ):
        points = angles[events & used]
        axes.scatter(points[:, 0], points[:, 1], points[:, 2], color=color, s=28, depthshade=False, gid=gid, zorder=5)
    corners = _plane_patch(angles[used], plane)
    axes.plot_surface(
        corners[..., 0], corners[..., 1], corners[..., 2], color=PLANE_COLOR, alpha=0.35, gid="plane", shade=False
    )
    # The outline keeps the plane visible as a line when it is seen edge-on.
    outline = corners.reshape(4, 3)[[0, 1, 3, 2, 0]]
    axes.plot(outline[:, 0], outline[:, 1], outline[:, 2], color=PLANE_COLOR, lw=2.0, gid="plane_outline")
    axes.set_xlabel("thigh (deg)", fontsize=8)
    axes.set_ylabel("shank (deg)", fontsize=8)
    axes.set_zlabel("foot (deg)", fontsize=8)
    axes.tick_params(labelsize=7)


def _plane_patch(data: np.ndarray, plane) -> np.ndarray:
    """(2, 2, 3) corners of the plane's rectangle that covers the data's projection."""
    normal = plane.normal
    origin = np.array([0.0, 0.0, plane.c])  # a point on the plane
    basis = np.linalg.svd(np.eye(3) - np.outer(normal, normal))[0][:, :2].T  # (2, 3) in-plane axes
    coords = (data - origin) @ basis.T
    lo, hi = coords.min(axis=0), coords.max(axis=0)
    u, v = np.meshgrid([lo[0], hi[0]], [lo[1], hi[1]])
    return origin + u[..., None] * basis[0] + v[..., None] * basis[1]


def _set_view(axes, data: np.ndarray, plane, view: str, main_direction_data: np.ndarray | None = None) -> None:
    """Orthographic camera along the plane (edge-on) or along its normal (from above)."""
    normal = plane.normal
    if view == "edge-on":
        own = data if main_direction_data is None else main_direction_data
        centred = own - own.mean(axis=0)
        main = np.linalg.svd(centred, full_matrices=False)[2][0]
        in_plane = main - (main @ normal) * normal
        direction = np.cross(normal, in_plane / np.linalg.norm(in_plane))
    else:
        direction = normal
    # Equal data scale on the three axes, so a direction in data space is the same
    # direction in the plot box (the camera is given in box space).
    lo, hi = data.min(axis=0), data.max(axis=0)
    margin = 0.05 * (hi - lo).max()
    lo, hi = lo - margin, hi + margin
    axes.set_xlim(lo[0], hi[0])
    axes.set_ylim(lo[1], hi[1])
    axes.set_zlim(lo[2], hi[2])
    axes.set_box_aspect(hi - lo)
    elevation = np.degrees(np.arcsin(np.clip(direction[2], -1, 1)))
    azimuth = np.degrees(np.arctan2(direction[1], direction[0]))
    axes.view_init(elev=elevation, azim=azimuth)
    axes.set_proj_type("ortho")


def resample_cycles(recording: GaitRecording, report: GaitReport, leg: int, values: np.ndarray) -> np.ndarray:
    """``values`` (T, 3) of each analysed cycle of ``leg`` over 0..100 %: ``(cycles, 101, 3)``.

    Cycles with a missing sample are left out.
    """
    basis = report.legs[LEG_NAMES[leg]].cycle_basis
    return cycle_waveforms(values, cycle_spans(recording, leg, basis), CYCLE_POINTS)


def cycle_curves(recording: GaitRecording, report: GaitReport, leg: int) -> np.ndarray:
    """Elevation angles of each analysed cycle over 0..100 % cycle: ``(cycles, 101, 3)``."""
    return resample_cycles(recording, report, leg, recording.elevation_deg[:, leg])


def _cycle_panels(
    sources: list[tuple[GaitRecording, GaitReport, np.ndarray, str]],
    titles: tuple[str, str, str],
    ylabel: str,
    suptitle: str,
) -> Figure:
    """Three panels of mean and spread over the gait cycle per leg; ``sources`` are
    (recording, report, values (T, 2, 3), label) with label "" for the main gait."""
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.6), sharex=True)
    percent = np.linspace(0, 100, CYCLE_POINTS)
    for recording, report, values, label in sources:
        for leg, name in enumerate(LEG_NAMES):
            curves = resample_cycles(recording, report, leg, values[:, leg])
            if curves.shape[0] == 0:
                continue
            mean, spread = curves.mean(axis=0), curves.std(axis=0)
            color = "0.55" if label else LEG_COLORS[name]
            style = "--" if label and name == "right" else "-"
            tag = f"{label} {name}".strip()
            for k, ax in enumerate(axes):
                ax.plot(percent, mean[:, k], color=color, ls=style, lw=1.6, label=f"{tag} (n={curves.shape[0]})")
                ax.fill_between(percent, mean[:, k] - spread[:, k], mean[:, k] + spread[:, k], color=color, alpha=0.2, lw=0)
    basis = sources[0][1].legs["left"].cycle_basis.replace("_", " ")
    for ax, title in zip(axes, titles):
        ax.set_title(title)
        ax.set_xlabel(f"% gait cycle ({basis} to {basis})" if basis != "whole" else "% of record")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, frameon=False)
    figure.suptitle(suptitle)
    figure.tight_layout(rect=(0, 0.04, 1, 1))
    _credit(figure, *(source[0].attribution for source in sources))
    return figure


def cycle_angles_figure(
    recording: GaitRecording,
    report: GaitReport,
    reference: tuple[GaitRecording, GaitReport] | None = None,
    reference_label: str = "human",
) -> Figure:
    """Thigh, shank and foot angles against % gait cycle, mean and spread per leg."""
    sources = [(recording, report, recording.elevation_deg, "")]
    if reference is not None:
        sources.append((reference[0], reference[1], reference[0].elevation_deg, reference_label))
    return _cycle_panels(sources, tuple(f"{segment} elevation" for segment in SEGMENT_NAMES), "angle (deg)",
                         f"Elevation angles over the gait cycle: {Path(report.source).name}")


def joints_from_elevation_deg(elevation_deg: np.ndarray) -> np.ndarray:
    """Sagittal joint angles in the walker's convention from elevation angles ``(T, 2, 3)`` -> ``(T, 6)``.

    hip = thigh elevation (pelvis taken as vertical), knee = shank - thigh
    (flexion negative), ankle = foot - shank - 90 (dorsiflexion positive).
    Used to put human marker data beside the robot's joint angles.
    """
    joints = np.stack([elevation_deg[..., 0], -knee_flexion_deg(elevation_deg), ankle_angle_deg(elevation_deg)],
                      axis=-1)  # (T, 2, 3)
    return joints.reshape(joints.shape[0], 6)


def joint_angles_figure(
    recording: GaitRecording,
    report: GaitReport,
    joint_angles_deg: np.ndarray,
    reference: tuple[GaitRecording, GaitReport] | None = None,
    reference_label: str = "human",
) -> Figure:
    """Hip, knee and ankle angles (``(T, 6)`` deg, leg order) against % gait cycle, with an optional human reference."""
    sources = [(recording, report, joint_angles_deg.reshape(-1, 2, 3), "")]
    if reference is not None:
        human_joints = joints_from_elevation_deg(reference[0].elevation_deg).reshape(-1, 2, 3)
        sources.append((reference[0], reference[1], human_joints, reference_label))
    return _cycle_panels(sources, ("hip (flexion +)", "knee (flexion -)", "ankle (dorsiflexion +)"),
                         "joint angle (deg)", f"Joint angles over the gait cycle: {Path(report.source).name}")


def kinematics_figure(summary: GaitReport, reference: KinematicReference, title: str) -> Figure:
    """Cycle-mean thigh, shank and foot elevation and knee flexion of both legs on the
    reference's mean +- sd band, from a gait report (one episode's or an aggregate)."""
    figure, axes = plt.subplots(1, 4, figsize=(15, 3.6), sharex=True)
    percent = np.linspace(0, 100, WAVEFORM_POINTS)
    band_mean = np.concatenate([reference.mean_deg, knee_flexion_deg(reference.mean_deg)[:, None]], axis=1)
    band_sd = np.concatenate([reference.sd_deg, reference.knee_sd_deg[:, None]], axis=1)
    titles = [f"{segment} elevation" for segment in SEGMENT_NAMES] + ["knee flexion (thigh - shank)"]
    for k, ax in enumerate(axes):
        ax.fill_between(percent, band_mean[:, k] - band_sd[:, k], band_mean[:, k] + band_sd[:, k], color="0.6",
                        alpha=0.35, lw=0, label=f"human mean +- sd (n={reference.cycles})")
        ax.plot(percent, band_mean[:, k], color="0.4", lw=1.2)
    knee_range = reference.normative.get("knee_peak_deg")
    if knee_range is not None:
        axes[3].axhspan(knee_range.low, knee_range.high, color="tab:green", alpha=0.12, lw=0,
                        label=f"human knee peak {knee_range.low:g}-{knee_range.high:g} deg")
    for name in LEG_NAMES:
        leg = summary.legs[name]
        waves = leg.waveform_deg
        if not waves:
            continue
        curves = np.stack([np.asarray(waves[s], dtype=float) for s in SEGMENT_NAMES], axis=1)
        curves = np.concatenate([curves, knee_flexion_deg(curves)[:, None]], axis=1)
        rms, r = leg.waveform_rms_deg or {}, leg.waveform_r or {}
        for k, ax in enumerate(axes):
            if k < 3 and rms.get(SEGMENT_NAMES[k]) is not None:
                value_r = r.get(SEGMENT_NAMES[k])
                label = f"{name}: RMS {rms[SEGMENT_NAMES[k]]:.0f} deg, r {value_r:.2f}" if value_r is not None \
                    else f"{name}: RMS {rms[SEGMENT_NAMES[k]]:.0f} deg"
            elif k == 3 and leg.knee_peak_deg is not None:
                label = f"{name}: peak {leg.knee_peak_deg:.0f} deg"
            else:
                label = name
            ax.plot(percent, curves[:, k], color=LEG_COLORS[name], lw=1.6, label=label)
    for ax, panel_title in zip(axes, titles):
        ax.set_title(panel_title)
        ax.set_xlabel("% gait cycle")
        ax.set_ylabel("angle (deg)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6.5, frameon=False)
    figure.suptitle(title)
    figure.tight_layout(rect=(0, 0.04, 1, 1))
    _credit(figure, reference.attribution)
    return figure


def contact_pattern_figure(recording: GaitRecording, s_min: np.ndarray, s_max: np.ndarray,
                           max_seconds: float | None = 6.0) -> Figure:
    """Which part of each foot touches the ground over time; heel strikes and toe offs marked.

    ``s_min``/``s_max`` (T, 2): the contact span along the foot, 0 = heel, 1 = toe
    (NaN without contact).
    """
    figure, axes = plt.subplots(2, 1, figsize=(11, 4.2), sharex=True)
    t = recording.t_s
    shown = t <= (t[0] + max_seconds) if max_seconds else np.ones_like(t, dtype=bool)
    for leg, (ax, name) in enumerate(zip(axes, LEG_NAMES)):
        lo, hi = s_min[:, leg], s_max[:, leg]
        touching = np.isfinite(lo) & shown
        # One polygon per leg (not a bar per step): fast to draw and small in SVG.
        ax.fill_between(t, np.nan_to_num(lo - 0.01), np.nan_to_num(hi + 0.01), where=touching,
                        step="post", color=LEG_COLORS[name], alpha=0.6, lw=0, gid="contact")
        for events, color, marker, gid, y in (
            (recording.heel_strike[:, leg], HEEL_STRIKE_COLOR, "v", "heel_strike", 1.12),
            (recording.toe_off[:, leg], TOE_OFF_COLOR, "^", "toe_off", -0.12),
        ):
            hits = np.flatnonzero(events & shown)
            ax.scatter(t[hits], np.full(hits.size, y), color=color, marker=marker, s=30, gid=gid, zorder=5)
        ax.set_ylim(-0.25, 1.25)
        ax.set_yticks([0, 0.5, 1], ["heel", "mid", "toe"])
        ax.set_ylabel(f"{name} foot")
        ax.axhspan(-0.25, 1 / 3, color="tab:blue", alpha=0.04)
        ax.axhspan(2 / 3, 1.25, color="tab:red", alpha=0.04)
        ax.grid(axis="x", alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    handles = [
        plt.Rectangle((0, 0), 1, 1, color="0.5", alpha=0.6, label="contact span along the foot"),
        plt.Line2D([], [], color=HEEL_STRIKE_COLOR, marker="v", ls="", label="heel strike"),
        plt.Line2D([], [], color=TOE_OFF_COLOR, marker="^", ls="", label="toe off"),
    ]
    figure.legend(handles=handles, loc="upper right", ncol=3, frameon=False, fontsize=8)
    figure.suptitle(f"Foot contact pattern: {Path(recording.source).parent.name or recording.source}", x=0.3)
    figure.tight_layout(rect=(0, 0, 1, 0.93))
    return figure


def motion_figure(frames: list[np.ndarray], labels: list[str], title: str) -> Figure:
    """Frames of one step side by side (the paper's Figs. 4 and 6), each cropped to the robot.

    The frames are joined into one image first (one image to draw, not five).
    """
    crops = [_crop_to_robot(frame) for frame in frames]
    gap = np.full((crops[0].shape[0], 8, 3), 255, dtype=np.uint8)
    strip = np.hstack([part for crop in crops for part in (crop, gap)][:-1])
    height, width = strip.shape[:2]
    figure = plt.figure(figsize=(width / 100, height / 100 + 0.7), dpi=100)
    axes = figure.add_axes((0, 0, 1, height / (height + 70)))
    axes.imshow(strip, interpolation="none")
    axes.axis("off")
    step = crops[0].shape[1] + gap.shape[1]
    for index, label in enumerate(labels):
        figure.text((index * step + crops[0].shape[1] / 2) / width, (height + 8) / (height + 70), label,
                    ha="center", va="bottom", fontsize=9)
    figure.suptitle(title, fontsize=10, y=0.99)
    return figure


def _crop_to_robot(frame: np.ndarray, width_share: float = 0.45) -> np.ndarray:
    """The camera follows the torso, so the robot is at the centre: keep the middle columns."""
    width = frame.shape[1]
    half = int(width * width_share / 2)
    return frame[:, width // 2 - half : width // 2 + half]
