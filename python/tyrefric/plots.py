"""Figures in the thesis' layout (matplotlib, Agg backend, PNG).

Drive figures (thesis Figs. 76-79 and their repeats in ch. 7): vehicle data; torques and
forces; brush-model quantities a, t, λ, x_t; friction state with both routes (01: Mz,
02: Fy), μ_used, μ_available and the fused estimate against the simulation truth.
Blue is the left wheel and red the right, as in the thesis. Brush figures (Figs. 68-74)
come from the C++ brush model (``tyrefric.brush``).
"""

from __future__ import annotations

import pathlib
from typing import List, Optional

import numpy as np
import pandas as pd

FIG_SIZE_IN = (12.0, 9.0)
FIG_DPI = 100          # -> 1200 x 900 px
LEFT, RIGHT = "tab:blue", "tab:red"


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _col(df: Optional[pd.DataFrame], name: str, wheel: Optional[str] = None) -> Optional[np.ndarray]:
    if df is None:
        return None
    keys = [name] if wheel is None else [f"{name}_{wheel}", f"{wheel}_{name}"]
    for k in keys:
        if k in df.columns:
            return df[k].to_numpy(dtype=float)
    return None


# PNG compression: level 1 of zlib writes the figures several times faster than Pillow's default
# (6) for files about a third larger; the pixels are the same.
PNG_OPTIONS = {"pil_kwargs": {"compress_level": 1}}


def _save(fig, path: pathlib.Path) -> pathlib.Path:
    fig.savefig(path, dpi=FIG_DPI, **PNG_OPTIONS)
    _pyplot().close(fig)
    return path


def _grid(plt, rows: int, cols: int, **kwargs):
    """``plt.subplots`` on the thesis' page with fixed margins [in]: constrained layout measured
    every text of a figure several times over, a quarter of the demo's time. The margins leave
    room for the suptitle, a panel's title above it, and its tick labels and axis labels."""
    fig, axes = plt.subplots(rows, cols, figsize=FIG_SIZE_IN, **kwargs)
    width, height = FIG_SIZE_IN
    top, bottom, left, right = 0.6, 0.5, 0.8, 0.2  # suptitle + title; x ticks + label; y ticks + label
    # Between rows: x tick labels (not with a shared x axis) and label, then the next title. Between
    # columns: y tick labels and label.
    row_gap, col_gap = (0.58 if kwargs.get("sharex") else 0.76), 0.9
    axes_height = (height - top - bottom - (rows - 1) * row_gap) / rows
    axes_width = (width - left - right - (cols - 1) * col_gap) / cols
    fig.subplots_adjust(left=left / width, right=1 - right / width, bottom=bottom / height, top=1 - top / height,
                        hspace=row_gap / axes_height, wspace=col_gap / axes_width)
    return fig, axes


def _panel(ax, title: str, unit: str):
    # y=1: where matplotlib's automatic title placement puts it on these axes (no ticks on top),
    # without measuring the axes at every draw.
    ax.set_title(title, fontsize=10, y=1.0)
    ax.set_ylabel(unit)
    ax.set_xlabel("t [s]")
    ax.grid(True, alpha=0.3)


def _lr(ax, df, name, scale=1.0, truth=None, truth_name=None, label=""):
    t = _col(df, "t")
    for w, colour in (("fl", LEFT), ("fr", RIGHT)):
        y = _col(df, name, w)
        if y is not None:
            ax.plot(t, y * scale, color=colour, lw=1.0, label=f"{label or name} {w.upper()[1]}")
        if truth is not None:
            yt = _col(truth, truth_name or name, w)
            if yt is not None:
                ax.plot(_col(truth, "t"), yt * scale, color=colour, lw=1.0, ls="--", alpha=0.7, label=f"truth {w.upper()[1]}")
    ax.legend(fontsize=7, loc="best")


def shade_invalid(ax, t: np.ndarray, valid: np.ndarray, label: str = "estimate_invalid") -> None:
    """Grey bands over the stretches where the estimator says its estimate is unknown
    (``estimate_invalid`` set; ``tyrefric.evaluation.valid_mask``)."""
    t = np.asarray(t, dtype=float)
    invalid = ~np.asarray(valid, dtype=bool)
    if t.size and invalid.any():
        ax.fill_between(t, 0.0, 1.0, where=invalid, step="post", color="0.85", linewidth=0,
                        transform=ax.get_xaxis_transform(), label=label, zorder=0)


def observed(values: Optional[np.ndarray]) -> Optional[np.ndarray]:
    """A per-sample μ with its unobservable samples (written as 0 by the estimator) as gaps (NaN)."""
    if values is None:
        return None
    v = np.asarray(values, dtype=float)
    return np.where(np.isfinite(v) & (v > 0.0), v, np.nan)


def mu_limits(ax, *series: Optional[np.ndarray], floor: float = 1.2) -> None:
    """y range from 0 to the data's maximum (at least ``floor``): nothing the estimator printed is clipped."""
    top, bottom = floor, 0.0
    for s in series:
        if s is not None and np.isfinite(s).any():
            top = max(top, 1.05 * float(np.nanmax(s)))
            bottom = min(bottom, float(np.nanmin(s)))
    ax.set_ylim(bottom - 0.02, top)


def drive_figures(drive: str, sensors: pd.DataFrame, results: pd.DataFrame, truth: pd.DataFrame,
                  out_dir: pathlib.Path, progress=None, *, estimator: str = "", config: str = "") -> List[pathlib.Path]:
    """The four thesis-layout figures of one drive; ``progress(fraction)`` after each.
    ``estimator`` and ``config`` name what produced ``results`` in the titles."""
    plt = _pyplot()
    tick = progress or (lambda f: None)
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    source = ", ".join(x for x in (f"estimator {estimator}" if estimator else "", f"config {config}" if config else "")
                       if x)
    source = f" ({source})" if source else ""

    # 1. Vehicle data (thesis Fig. 76).
    fig, axes = _grid(plt, 3, 2)
    t = _col(sensors, "t")
    axes[0, 0].plot(t, _col(sensors, "ay"), color="k", lw=0.8); _panel(axes[0, 0], "lateral acceleration ay", "m/s²")
    axes[0, 1].plot(t, np.degrees(_col(sensors, "yaw_rate")), color="k", lw=0.8); _panel(axes[0, 1], "yaw rate", "deg/s")
    axes[1, 0].plot(t, np.degrees(_col(sensors, "steering_wheel_angle")), color="k", lw=0.8)
    _panel(axes[1, 0], "steering-wheel angle", "deg")
    vx = _col(results, "vx")
    vy = _col(results, "vy")
    rt = _col(results, "t")
    axes[1, 1].plot(t, _col(sensors, "vx_sensor") * 3.6, color="0.6", lw=0.8, label="sensor")
    if vx is not None:
        axes[1, 1].plot(rt, vx * 3.6, color="k", lw=1.0, label="CG")
    axes[1, 1].legend(fontsize=7); _panel(axes[1, 1], "Vx", "km/h")
    axes[2, 0].plot(t, _col(sensors, "vy_sensor") * 3.6, color="0.6", lw=0.8, label="sensor")
    if vy is not None:
        axes[2, 0].plot(rt, vy * 3.6, color="k", lw=1.0, label="CG")
    axes[2, 0].legend(fontsize=7); _panel(axes[2, 0], "Vy", "km/h")
    for name, colour, label in (("slip_angle_front", "tab:green", "αF"), ("slip_angle_rear", "tab:purple", "αR")):
        y = _col(results, name)
        if y is not None:
            axes[2, 1].plot(rt, np.degrees(y), color=colour, lw=1.0, label=label)
    tt = _col(truth, "t")
    axes[2, 1].plot(tt, np.degrees(0.5 * (_col(truth, "alpha", "fl") + _col(truth, "alpha", "fr"))), color="tab:green",
                    ls="--", lw=0.8, label="αF truth")
    axes[2, 1].legend(fontsize=7); _panel(axes[2, 1], "slip angles", "deg")
    fig.suptitle(f"{drive}: vehicle data{source}")
    paths.append(_save(fig, out_dir / f"{drive}_vehicle.png"))
    tick(0.25)

    # 2. Torques and forces (thesis Fig. 77).
    fig, axes = _grid(plt, 3, 2)
    _lr(axes[0, 0], results, "mz_total", truth=truth, truth_name="total_moment", label="Mz,tot"); _panel(axes[0, 0], "total moment about the steering axis", "N m")
    _lr(axes[0, 1], results, "mz_tyre", truth=truth, truth_name="mz", label="Mz"); _panel(axes[0, 1], "tyre aligning moment", "N m")
    _lr(axes[1, 0], results, "mz_pneumatic", label="Mz,p"); _panel(axes[1, 0], "moment of the pneumatic trail", "N m")
    _lr(axes[1, 1], sensors, "tie_rod_force", truth=truth, label="FTR"); _panel(axes[1, 1], "tie-rod forces", "N")
    _lr(axes[2, 0], results, "fy", truth=truth, label="Fy"); _panel(axes[2, 0], "lateral forces", "N")
    _lr(axes[2, 1], results, "fz", truth=truth, label="Fz"); _panel(axes[2, 1], "wheel loads", "N")
    fig.suptitle(f"{drive}: torques and forces (dashed: truth){source}")
    paths.append(_save(fig, out_dir / f"{drive}_torques_forces.png"))
    tick(0.5)

    # 3. Brush-model quantities (thesis Fig. 78).
    fig, axes = _grid(plt, 2, 2)
    _lr(axes[0, 0], results, "half_contact_length", label="a"); _panel(axes[0, 0], "half contact length a", "m")
    _lr(axes[0, 1], results, "trail", truth=truth, label="t"); _panel(axes[0, 1], "pneumatic trail t (truth: apparent -Mz/Fy)", "m")
    _lr(axes[1, 0], results, "adhesion_fraction", truth=truth, label="λ"); _panel(axes[1, 0], "adhesion fraction λ (truth: (1-u)^(1/3))", "-")
    _lr(axes[1, 1], results, "transition_point", label="xt"); _panel(axes[1, 1], "transition point x_t", "m")
    fig.suptitle(f"{drive}: brush tyre model quantities{source}")
    paths.append(_save(fig, out_dir / f"{drive}_brush_model.png"))
    tick(0.75)

    # 4. Friction state (thesis Fig. 79), with the fused estimate and the truth. Grey: the
    # estimator's estimate_invalid; per-sample routes drawn only where they were observable.
    from tyrefric.evaluation import valid_mask

    fig, axes = _grid(plt, 4, 2, sharex=True)
    rows = (("mu_potential_mz", "μ potential 01 (Mz route)"), ("mu_potential_fy", "μ potential 02 (Fy route)"),
            ("mu_used", "μ used"), ("mu_available", "μ available"))
    for c, (w, colour) in enumerate((("fl", LEFT), ("fr", RIGHT))):
        valid = valid_mask(results, w)
        fused = _col(results, "mu_potential", w)
        for r, (name, title) in enumerate(rows):
            ax = axes[r, c]
            shade_invalid(ax, rt, valid)
            y = _col(results, name, w)
            truth_mu = _col(truth, "mu", w)
            if r < 2:
                per_sample = observed(y)
                if per_sample is not None:
                    ax.plot(rt, per_sample, color=colour, lw=0.6, alpha=0.6, label="per sample")
                ax.plot(rt, np.where(valid, fused, np.nan), color="k", lw=1.2, label="fused (valid)")
                ax.plot(rt, np.where(valid, np.nan, fused), color="k", lw=0.8, alpha=0.35, label="fused (invalid)")
                ax.plot(tt, truth_mu, color="tab:green", lw=1.2, ls="--", label="truth μ")
                mu_limits(ax, per_sample, fused, truth_mu)
            else:
                truth_name = "mu_used" if name == "mu_used" else "mu_available"
                if y is not None:
                    ax.plot(rt, y, color=colour, lw=0.8, label="estimate")
                yt = _col(truth, truth_name, w)
                ax.plot(tt, yt, color="tab:green", lw=1.0, ls="--", label="truth")
                mu_limits(ax, y, yt, floor=1.0)
            _panel(ax, f"{title} {'left' if w == 'fl' else 'right'}", "μ [-]")
            ax.legend(fontsize=6, loc="lower left", ncol=2)
    fig.suptitle(f"{drive}: friction state of the front tyres{source}; grey: estimate_invalid")
    paths.append(_save(fig, out_dir / f"{drive}_friction_state.png"))
    tick(1.0)
    return paths


# ---------------------------------------------------------------- brush model (Figs. 68-74)

def brush_figures(out_dir: pathlib.Path, *, fz: float = 4000.0, a: float = 0.0633,
                  cornering_stiffness: float = 70000.0, seed: int = 68) -> List[pathlib.Path]:
    """The thesis' brush-model figures 68-74 from the C++ brush model."""
    from tyrefric import brush

    plt = _pyplot()
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    mus = (0.25, 0.5, 0.75, 1.0)
    alpha = np.radians(np.linspace(0.0, 12.0, 481))
    paths = []

    # Fig. 68: normalised Fy, Mz and trail vs slip angle.
    fig, ax = plt.subplots(figsize=FIG_SIZE_IN, constrained_layout=True)
    ax2 = ax.twinx()
    for mu, colour in zip(mus, ("tab:blue", "tab:orange", "tab:green", "tab:red")):
        f = brush.forward(mu, fz, a, alpha, cornering_stiffness)
        ax.plot(np.degrees(alpha), f.fy / fz, color=colour, label=f"Fy/Fz μ = {mu}")
        ax.plot(np.degrees(alpha), -f.trail / a, color=colour, ls="--", label=f"-t/a μ = {mu}")
        ax2.plot(np.degrees(alpha), np.abs(f.mz) / (a * fz), color=colour, ls="-.")
    ax.set_xlabel("α [deg]"); ax.set_ylabel("Fy/Fz (solid), -t/a (dashed) [-]"); ax2.set_ylabel("|Mz|/(a Fz) (dash-dotted) [-]")
    ax.grid(True, alpha=0.3); ax.legend(fontsize=7, ncol=2)
    ax.set_title("Fig. 68: normalised lateral force, aligning torque and pneumatic trail vs slip angle")
    paths.append(_save(fig, out_dir / "fig68_normalised_force_torque_trail.png"))

    # Fig. 69: adhesion fraction vs normalised trail (the inversion's table, Table 2).
    fig, ax = plt.subplots(figsize=FIG_SIZE_IN, constrained_layout=True)
    rho = np.linspace(0.0, 1.0 / 3.0, 301)
    ax.plot(rho, brush.adhesion_from_trail(rho), color="k")
    table = np.array(brush.characteristic_table(0.1))
    ax.plot(table[:, 1], table[:, 0], "o", color="tab:red", label="Table 2")
    ax.set_xlabel("t/a [-]"); ax.set_ylabel("λ [-]"); ax.grid(True, alpha=0.3); ax.legend()
    ax.set_title("Fig. 69: adhesion fraction λ as a function of the normalised pneumatic trail")
    paths.append(_save(fig, out_dir / "fig69_adhesion_vs_trail.png"))

    # Fig. 70: size of the adhesion region vs slip angle.
    fig, ax = plt.subplots(figsize=FIG_SIZE_IN, constrained_layout=True)
    for mu in mus:
        ax.plot(np.degrees(alpha), 100 * brush.forward(mu, fz, a, alpha, cornering_stiffness).adhesion_fraction, label=f"μ = {mu}")
    ax.set_xlabel("α [deg]"); ax.set_ylabel("adhesion region [%]"); ax.grid(True, alpha=0.3); ax.legend()
    ax.set_title("Fig. 70: size of the adhesion region vs slip angle")
    paths.append(_save(fig, out_dir / "fig70_adhesion_vs_slip.png"))

    # Fig. 71: sensitivities of Fy and Mz to μ.
    fig, ax = plt.subplots(figsize=FIG_SIZE_IN, constrained_layout=True)
    lam = np.linspace(0.0, 1.0, 201)
    sens = brush.sensitivity(lam)
    for key, value in sens.items():
        ax.plot(100 * lam, value, label=key)
    ax.set_xlabel("adhesion region λ [%]"); ax.set_ylabel("sensitivity to μ [-]"); ax.grid(True, alpha=0.3); ax.legend()
    ax.set_title("Fig. 71: sensitivity of Fy and Mz to the friction coefficient")
    paths.append(_save(fig, out_dir / "fig71_sensitivity.png"))

    # Fig. 72: Gough plot with varying μ and bristle stiffness.
    fig, ax = plt.subplots(figsize=FIG_SIZE_IN, constrained_layout=True)
    for mu in mus:
        for k, ls in ((0.7, ":"), (1.0, "-"), (1.3, "--")):
            f = brush.forward(mu, fz, a, alpha, k * cornering_stiffness)
            ax.plot(f.fy, -f.mz, ls=ls, color="C%d" % mus.index(mu), label=f"μ = {mu}, c_p × {k}")
    ax.set_xlabel("Fy [N]"); ax.set_ylabel("-Mz [N m]"); ax.grid(True, alpha=0.3); ax.legend(fontsize=7, ncol=2)
    ax.set_title("Fig. 72: Gough plot, varying friction coefficient and brush element stiffness")
    paths.append(_save(fig, out_dir / "fig72_gough_plot.png"))

    # Fig. 73: friction potential from the normalised aligning torque (iso-μ lines over λ).
    fig, ax = plt.subplots(figsize=FIG_SIZE_IN, constrained_layout=True)
    for mu in mus:
        f = brush.forward(mu, fz, a, alpha, cornering_stiffness)
        inv = brush.invert(f.fy, f.mz, fz, a)
        ok = (f.adhesion_fraction > 0.05) & (f.adhesion_fraction < 0.95)
        ax.plot(np.abs(f.mz[ok]) / (a * fz), inv.mu_potential_mz[ok], label=f"μ = {mu}")
    ax.set_xlabel("|Mz|/(a Fz) [-]"); ax.set_ylabel("μ potential, Mz route [-]"); ax.grid(True, alpha=0.3); ax.legend()
    ax.set_title("Fig. 73: friction potential estimated from the normalised aligning torque")
    paths.append(_save(fig, out_dir / "fig73_potential_from_torque.png"))

    # Fig. 74: proof of concept — noisy simulated Fy, Mz over a slip ramp, inverted.
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, 10.0, 1001)
    alpha_t = np.radians(8.0) * t / t[-1]
    f = brush.forward(0.8, fz, a, alpha_t, cornering_stiffness)
    fy = f.fy + rng.normal(0.0, 20.0, t.size)
    mz = f.mz + rng.normal(0.0, 1.0, t.size)
    inv = brush.invert(fy, mz, fz, a, sigma={"fy": 20.0, "mz": 1.0})
    fig, axes = plt.subplots(3, 1, figsize=FIG_SIZE_IN, constrained_layout=True, sharex=True)
    axes[0].plot(t, inv.mu_potential_mz, lw=0.8, label="01 (Mz)"); axes[0].plot(t, inv.mu_potential_fy, lw=0.8, label="02 (Fy)")
    axes[0].axhline(0.8, color="k", ls="--", label="true μ"); axes[0].set_ylim(0, 1.5); axes[0].legend(); axes[0].set_ylabel("μ potential")
    axes[1].plot(t, inv.mu_used); axes[1].set_ylabel("μ used")
    axes[2].plot(t, inv.mu_available); axes[2].set_ylabel("μ available"); axes[2].set_xlabel("t [s] (slip ramp 0-8 deg)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.suptitle("Fig. 74: simulation of friction potential, used and available (true μ = 0.8)")
    paths.append(_save(fig, out_dir / "fig74_proof_of_concept.png"))
    return paths


def replay_figure(results: pd.DataFrame, path: pathlib.Path, *, config: str = "") -> pathlib.Path:
    """``tyrefric replay --plot``: fused μ_potential (valid solid, invalid faint, grey bands where the
    estimator says estimate_invalid), its σ band and μ_used per front wheel, and the stale input."""
    from tyrefric.estimator import Flag
    from tyrefric.evaluation import valid_mask

    plt = _pyplot()
    t = results["t"].to_numpy(dtype=float)
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(9, 7.5), constrained_layout=True)
    for ax, (wheel, colour) in zip(axes[:2], (("fl", LEFT), ("fr", RIGHT))):
        valid = valid_mask(results, wheel)
        mu = results[f"mu_potential_{wheel}"].to_numpy(dtype=float)
        std = results[f"mu_potential_std_{wheel}"].to_numpy(dtype=float)
        used = results[f"mu_used_{wheel}"].to_numpy(dtype=float)
        shade_invalid(ax, t, valid)
        ax.plot(t, np.where(valid, mu, np.nan), color=colour, label=f"μ potential {wheel.upper()} (valid)")
        ax.plot(t, np.where(valid, np.nan, mu), color=colour, alpha=0.3, lw=0.8, label="μ potential (invalid)")
        ax.fill_between(t, np.where(valid, mu - std, np.nan), np.where(valid, mu + std, np.nan), color=colour,
                        alpha=0.2, label="± σ")
        ax.plot(t, used, color=colour, linestyle=":", label=f"μ used {wheel.upper()}")
        ax.set_ylabel(f"{wheel.upper()} friction μ [-]")
        mu_limits(ax, mu, used)
        ax.legend(loc="lower left", fontsize=7, ncol=2)
        ax.grid(True, alpha=0.3)
    stale = (results["vehicle_flags"].to_numpy().astype(np.int64) & int(Flag.stale_input)) != 0
    axes[2].step(t, stale.astype(int), where="post", label="stale input")
    for wheel, colour in (("fl", LEFT), ("fr", RIGHT)):
        axes[2].step(t, (~valid_mask(results, wheel)).astype(float) * 0.5 + (0.02 if wheel == "fr" else 0.0),
                     where="post", color=colour, label=f"{wheel.upper()} estimate_invalid (0.5)")
    axes[2].set_ylabel("flag")
    axes[2].set_xlabel("time since the log's first frame [s]")
    axes[2].legend(loc="best", fontsize=7)
    fig.suptitle(f"tyrefric replay: estimator FrictionEstimator{', config ' + config if config else ''}; "
                 "grey: estimate_invalid")
    fig.savefig(path, dpi=100, format="png")  # staged outputs have no .png suffix
    plt.close(fig)
    return pathlib.Path(path)
