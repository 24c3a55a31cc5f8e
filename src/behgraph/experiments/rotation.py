"""`rotation`: the paper's posture test — foot slip while the body turns from −A to +A.

Legs stand at their reference positions; graphs/rotation.beh has the balance level rotate the
body about the vertical axis, first to −A, then to +A (A = 15° by default). Three variants of
the balance level, each on the same actuators (`Options.actuators`, default "uneven": a robot
preset of behgraph.robot.config.PRESETS) and seeds (the seed of the per-joint actuator spread,
and of the sensor noise). The actuators are the experiment's own, so a robot preset
(`Options.robot_preset`, `--robot-preset realistic`) gives only its sensors: with `realistic`
the sweep runs on the uneven servos and the sensor noise of real parts, as every other
experiment runs with that noise:

- `coordinated`: the paper's mechanism — new commands from the last *commanded* foot positions,
  and every leg waits while a supporting leg lags its command by more than the threshold;
- `uncoordinated`: commands from the *measured* foot positions, no waiting (the paper's
  "first approach");
- `no_wait`: commands from the commanded positions but no waiting (a precomputed trajectory,
  as a centralised controller executes it).

Foot slip, per foot: the largest horizontal distance of the foot (ground truth, world frame)
from where it stood when the −A → +A rotation began, over that rotation and one second after
it. The paper: below 1 cm with coordination; 3–4 cm in FZI's implementation.

The sweep runs at 1 ms physics (`TIME_STEP`), not the 2 ms every other run uses: its figure is
the tail of the foot slip under lagging servos, and at 2 ms the worst of ten seeds passes 1 cm
about four times as often (docs/robot.md, "Physics time step").
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from behgraph.compiler.overrides import Overrides
from behgraph.experiments.base import GRAPHS_DIR, Experiment, Options, Table, by_label, fmt
from behgraph.experiments.runs import Job, Outcome
from behgraph.experiments.sweep import DONE, SWEEP
from behgraph.robot.config import LEG_NAMES, PRESETS
from behgraph.runs.session import RunOptions

GRAPH = str(GRAPHS_DIR / "rotation.beh")
WAIT_PORT = "body.standing.balance.watch.wait"  # a message while the legs wait for a lagging one
TIMEOUT_S = 30.0  # per phase of the sweep
TIME_STEP = 0.001  # s: the physics step of the sweep (above)
PAPER = {"coordinated_max_foot_slip_m": "< 0.01", "fzi_max_foot_slip_m": "0.03 – 0.04"}

# variant -> (coordinated, constants of graphs/rotation.beh set with -D)
VARIANTS: dict[str, tuple[bool, dict[str, float]]] = {
    "coordinated": (True, {}),
    "uncoordinated": (False, {}),
    "no_wait": (True, {"WAIT_THRESHOLD": 1e9}),  # no lag is ever large enough to wait for
}


def seed_count(options: Options) -> int:
    return min(options.seeds, 2) if options.quick else options.seeds


def seeds(options: Options) -> range:
    """The actuator (and sensor-noise) seeds: first_seed onwards."""
    return range(options.first_seed, options.first_seed + seed_count(options))


def jobs(options: Options) -> list[Job]:
    out = []
    sets = {"sweep.amplitude_deg": options.amplitude_deg}
    for variant, (coordinated, defines) in VARIANTS.items():
        for seed in seeds(options):
            run = RunOptions(
                seconds=0.5 + 2 * TIMEOUT_S + 1.0,
                seed=seed,  # flat ground: the seed of the sensor noise alone
                actuators=options.actuators,
                actuator_seed=seed,
                physics_time_step=TIME_STEP,
                coordinated=coordinated,
                overrides=Overrides.of(defines=defines, sets=sets),
                probes=("sweep.phase", WAIT_PORT),
                stop_port="sweep.finished",
                stop_delay=1.0,
            )
            out.append(Job(graph=GRAPH, options=run, label=variant))
    return out


def foot_slip(outcome: Outcome) -> dict[str, Any]:
    """Slip per foot over the −A → +A rotation, and how the rotation went."""
    phase = outcome.probes["sweep.phase"]
    start = int(np.argmax(phase >= SWEEP)) if (phase >= SWEEP).any() else 0
    feet = outcome.trace.feet[start:, :, :2]
    slip = np.hypot(*(feet - feet[0]).transpose(2, 0, 1)).max(axis=0)
    whole = outcome.trace.feet[:, :, :2]
    whole_slip = np.hypot(*(whole - whole[0]).transpose(2, 0, 1)).max(axis=0)
    yaw = np.degrees(outcome.trace.tilt[:, 2] - outcome.trace.tilt[0, 2])
    done = np.flatnonzero(phase >= DONE)
    dt = outcome.trace.dt
    sweep_s = (done[0] - start) * dt if len(done) else None
    return {
        "actuator_seed": outcome.job.options.actuator_seed,
        "max_foot_slip_m": float(slip.max()),
        "foot_slip_m": {LEG_NAMES[leg]: float(slip[leg]) for leg in range(len(slip))},
        "max_foot_slip_whole_run_m": float(whole_slip.max()),
        "yaw_range_deg": [float(yaw.min()), float(yaw.max())],
        "sweep_seconds": sweep_s,
        # The body arrived at +A before the sweep's timeout (else it stopped short of it).
        "completed": sweep_s is not None and sweep_s < TIMEOUT_S - 2 * dt,
        "waiting_share": float(np.nan_to_num(outcome.probes[WAIT_PORT]).mean()),
    }


def analyse(outcomes: Sequence[Outcome], options: Options) -> dict[str, Any]:
    result: dict[str, Any] = {
        "amplitude_deg": options.amplitude_deg,
        "actuators": {
            "setting": options.actuators,
            "overrides": PRESETS[options.actuators].get("actuators", {}),
        },
        "sensors": options.robot_preset or "default",
        "seeds": seed_count(options),
        "paper": PAPER,
    }
    for variant, group in by_label(outcomes).items():
        runs = [foot_slip(o) for o in group]
        per_foot = {name: max(run["foot_slip_m"][name] for run in runs) for name in LEG_NAMES}
        result[variant] = {
            "max_foot_slip_m": max(run["max_foot_slip_m"] for run in runs),
            "median_max_foot_slip_m": float(np.median([r["max_foot_slip_m"] for r in runs])),
            "foot_slip_m": per_foot,
            "completed": sum(run["completed"] for run in runs),
            "per_seed": runs,
        }
    coordinated = result.get("coordinated", {}).get("max_foot_slip_m")
    uncoordinated = result.get("uncoordinated", {}).get("max_foot_slip_m")
    if coordinated and uncoordinated:
        result["uncoordinated_over_coordinated"] = uncoordinated / coordinated
    return result


def coordination_pays(result: dict[str, Any]) -> bool:
    """The paper's rotation result in `analyse`'s figures: the coordinated variant's worst foot
    slip is below 1 cm, and the uncoordinated variant fails — its feet slip at least three times
    as far, or it gets stuck short of +A on some seed (no leg waits; a leg fighting the others
    then moves so little that no foot slips: about a third of the seeds at either physics step,
    docs/robot.md "Physics time step")."""
    coordinated, uncoordinated = result["coordinated"], result["uncoordinated"]
    slips = uncoordinated["max_foot_slip_m"] >= 3 * coordinated["max_foot_slip_m"]
    runs = len(uncoordinated.get("per_seed", []))
    stuck = uncoordinated.get("completed", runs) < runs
    return bool(coordinated["max_foot_slip_m"] < 0.01 and (slips or stuck))


def table(result: dict[str, Any]) -> Table:
    rows = []
    for variant in VARIANTS:
        if variant not in result:
            continue
        entry = result[variant]
        seconds = [r["sweep_seconds"] for r in entry["per_seed"] if r["sweep_seconds"]]
        rows.append(
            [
                variant,
                fmt(entry["max_foot_slip_m"] * 1000, "{:.1f}"),
                fmt(entry["median_max_foot_slip_m"] * 1000, "{:.1f}"),
                " ".join(f"{v * 1000:.1f}" for v in entry["foot_slip_m"].values()),
                fmt(float(np.mean(seconds)) if seconds else None, "{:.1f}"),
                f"{entry['completed']}/{len(entry['per_seed'])}",
            ]
        )
    rows.append(["paper: with coordination", "< 10", "", "", "", ""])
    rows.append(["paper: FZI's implementation", "30 – 40", "", "", "", ""])
    title = (
        f"rotation ±{result['amplitude_deg']:g}° ({result['actuators']['setting']} actuators, "
        f"{result.get('sensors', 'default')} sensors, "
        f"{result['seeds']} seed(s)); paper: < 10 mm coordinated, 30–40 mm FZI"
    )
    columns = [
        "variant",
        "max slip mm",
        "median mm",
        "per foot mm (L1..R3)",
        "sweep s",
        "reached +A",
    ]
    return Table(title, columns, rows)


def plot(outcomes: Sequence[Outcome], result: dict[str, Any], out_dir: Path) -> list[str]:
    from behgraph.experiments.plotting import plt, save

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    groups = by_label(outcomes)
    first = outcomes[0].job.options.actuator_seed if outcomes else 0
    for variant, group in groups.items():
        outcome = group[0]
        t = outcome.trace.time
        yaw = np.degrees(outcome.trace.tilt[:, 2] - outcome.trace.tilt[0, 2])
        axes[0].plot(t, yaw, label=variant)
        slip = foot_slip(outcome)
        axes[1].bar(
            np.arange(len(LEG_NAMES)) + 0.27 * list(groups).index(variant),
            [v * 1000 for v in slip["foot_slip_m"].values()],
            width=0.27,
            label=variant,
        )
    axes[0].set_xlabel("time (s)")
    axes[0].set_ylabel("body yaw (deg)")
    axes[0].set_title(f"body rotation (seed {first})")
    axes[0].legend(fontsize=8)
    axes[1].axhline(10, color="k", ls="--", lw=1, label="paper: coordinated < 10 mm")
    axes[1].axhspan(30, 40, color="tab:red", alpha=0.15, label="FZI (paper)")
    axes[1].set_xticks(np.arange(len(LEG_NAMES)) + 0.27, LEG_NAMES)
    axes[1].set_ylabel("foot slip (mm)")
    axes[1].set_title(f"slip per foot during −A → +A (seed {first})")
    axes[1].legend(fontsize=8)
    return save(fig, out_dir, "rotation.png")


EXPERIMENT = Experiment(
    "rotation", "body yaw −A → +A on standing legs: foot slip", jobs, analyse, table, plot
)
