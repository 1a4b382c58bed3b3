"""Run reports: plots of a run's time series and a Markdown summary.

``grainflow report RUN_DIR`` reads ``timeseries.csv`` and ``run.json`` of a
finished run and writes ``report/`` beside them.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

import numpy as np

__all__ = ["write_run_report", "read_timeseries"]


def read_timeseries(path: str | Path) -> dict[str, np.ndarray]:
    """Columns of a run's ``timeseries.csv`` (time [s], step, n_particles, energies [J], contacts, ...)."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise ValueError(f"{path} holds no rows")
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def write_run_report(run_dir: Path) -> dict:
    """Write ``run_dir/report/{energy,contacts}.png`` and ``report.md``.

    Returns
    -------
    dict
        ``markdown``: path of the summary; ``plots``: paths of the PNG files.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run_dir = Path(run_dir)
    ts_path = run_dir / "timeseries.csv"
    if not ts_path.exists():
        raise FileNotFoundError(f"{ts_path} not found: is {run_dir} the output folder of a grainflow run?")
    ts = read_timeseries(ts_path)
    info = json.loads((run_dir / "run.json").read_text()) if (run_dir / "run.json").exists() else {}
    rep = run_dir / "report"
    rep.mkdir(exist_ok=True)
    t = ts["time"]

    fig, ax = plt.subplots(figsize=(6, 4))
    # Energies start at exactly zero (particles at rest): plot them on a log
    # axis from six decades below the peak, where the dynamics lies.
    peak = max(ts["ke_translational"].max(), ts["ke_rotational"].max())
    floor = peak * 1e-6 if peak > 0 else 1e-12
    ax.semilogy(t, np.maximum(ts["ke_translational"], floor), label="translational")
    ax.semilogy(t, np.maximum(ts["ke_rotational"], floor), label="rotational")
    ax.set_ylim(bottom=floor)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("kinetic energy [J]")
    ax.legend()
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    energy_png = rep / "energy.png"
    fig.savefig(energy_png, dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6, 4))
    n = np.maximum(ts["n_particles"], 1)
    ax.plot(t, 2 * ts["contacts"] / n, label="contacts per particle (incl. walls)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("contacts per particle [-]")
    ax2 = ax.twinx()
    ax2.plot(t, ts["max_overlap_ratio"], color="C3", label="max overlap / radius")
    ax2.set_ylabel("max overlap / radius [-]", color="C3")
    fig.tight_layout()
    contacts_png = rep / "contacts.png"
    fig.savefig(contacts_png, dpi=120)
    plt.close(fig)

    lines = [f"# Run report: {run_dir.name}", ""]
    if info:
        lines += [f"- case: `{info.get('case')}`", f"- simulated time: {info.get('time'):.6g} s in "
                  f"{info.get('steps')} steps (dt = {info.get('dt'):.3g} s) on {info.get('ranks')} rank(s)",
                  f"- particles: {info.get('particles')}", f"- wall time: {info.get('wall_time_s'):.2f} s"]
        if info.get("dt_over_bound") is not None:
            lines.append(f"- dt / (0.2 min(Δt_R, t_H)) = {info['dt_over_bound']:.3f} "
                         f"(Δt_R = {info['rayleigh_time']:.3g} s, t_H = {info['hertz_time']:.3g} s)")
        for w in info.get("warnings", []):
            lines.append(f"- warning: {w}")
    lines += ["", "| quantity | start | end | max |", "|---|---|---|---|"]
    for k in ("ke_translational", "ke_rotational", "contacts", "max_overlap_ratio"):
        lines.append(f"| {k} | {ts[k][0]:.4g} | {ts[k][-1]:.4g} | {ts[k].max():.4g} |")
    lines += ["", "![kinetic energy](energy.png)", "", "![contacts](contacts.png)", ""]
    md = rep / "report.md"
    md.write_text("\n".join(lines))
    return {"markdown": md, "plots": [energy_png, contacts_png]}
