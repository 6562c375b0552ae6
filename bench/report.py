"""docs/benchmarks.md from the stored bench runs in bench/results/: ``python -m bench.report``.

``make docs`` runs it. Every table in the page is rendered from a file a bench wrote with
``--save`` (`bench.store`; bench_pareto's ``.npz``), by the same report function that the
bench's ``--load`` prints; nothing in it is typed by hand but the few lines of fixed
interpretation below, which quote no figure. Each section gives the command that made its
file and the file's metadata line (commit, lock, machine, load, date). The page is written
atomically and only when it changed; the same files give the same bytes. ``--check`` writes
nothing and exits 1 when the page is not what the files give.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bench import (
    bench_clearance,
    bench_cli,
    bench_continuous,
    bench_dynamics,
    bench_motion,
    bench_pareto,
    bench_proof,
    bench_quality,
    bench_reach,
    bench_speed,
    bench_sweep,
    bench_time,
    store,
)

PAGE = store.ROOT / "docs" / "benchmarks.md"


@dataclass(frozen=True)
class Section:
    """One stored run in the page: its file in bench/results/, heading, renderer and text."""

    file: str
    title: str
    render: Callable[[Path], tuple[dict[str, Any], str]]
    """The file's metadata and its report (markdown)."""
    text: str
    """Fixed interpretation, after the table; no figures (those come from the file)."""


def _json(
    report: Callable[[dict[str, Any]], str], bench: str
) -> Callable[[Path], tuple[dict[str, Any], str]]:
    """A renderer of a JSON file stored by ``bench`` whose report function is ``report``."""

    def render(path: Path) -> tuple[dict[str, Any], str]:
        document = store.load(path, bench)
        return document["metadata"], report(document["data"])

    return render


def _pareto(path: Path) -> tuple[dict[str, Any], str]:
    metadata = bench_pareto.load_metadata(path)
    if metadata is None:
        raise SystemExit(f"{path}: no metadata (stored before --save recorded it): run it again")
    return metadata, bench_pareto.markdown(path)


INTRO = """\
# Benchmarks

<!-- Rendered by `python -m bench.report` (`make docs`) from the stored runs in bench/results/.
Do not edit: re-run the command of a section with `--save`, then `make docs`. -->

Every table below is rendered from a run stored by the command above it (`--save`; the same
command with `--load FILE` prints the table again from the file without running). The line
under each command gives the commit the run measured (and whether the work tree had other
changes), the first digits of the lock file's sha256, the machine and its load when the run
started. The machine is shared and noisy: times are medians, and every comparison is a ratio
to a baseline measured in the same run, never to a figure from another run.
"""

SECTIONS = (
    Section(
        "quality.json",
        "Search quality against the certified optimum",
        _json(bench_quality.report, bench_quality.NAME),
        """\
On the kinematic-only tasks (q, v and a limits only) the kinematic LP (`kinematic_bound`,
HiGHS, cutting planes at the exact extremes) is the certified global optimum, cross-checked
by a second, independently built LP in `bench/quality_lp.py` ("own LP"). Results are judged
by the exact rule (every limit at every instant); the GA itself screens with a conservative
bound (docs/method.md section 5), which keeps its best a little above the continuous-time
optimum that the polish reaches. The `default` GA alone is weaker above about 16 parameters
(UR5 with 2 knots, D = 24); `solve` closes that with the polish and the certificate, and the
engine with the `cma` preset reaches the optimum there without either. The `paper` preset
(Huang, Xu and Liang 2006 as written: 16-bit binary coding) is far from the optimum or
infeasible on most tasks.""",
    ),
    Section(
        "speed-paper.json",
        "Speed to the optimum: `solve`, the GA engine, CMA-ES (pycma) and scipy's DE",
        _json(bench_speed.report, bench_speed.NAME),
        """\
Every method runs on the same `ProblemFitness` and the same budget (the task's population x
generations); time and evaluations count from the start of each method until its best
feasible point is within 1 % and 0.1 % of the best known value (the best any method reached
in the run), every dynamics call counted, the polish's and the restoration's included. A
seed that never reaches a target counts as infinite, so a median of "-" means at least half
the seeds never got there. `solve` is the CLI's pipeline (LP bound, restored and polished LP
start, seeded GA, polish); `ga` the engine alone with the `default` preset (L-SHADE), `ga-cma`
the engine with the `cma` preset (CMA-ES inside the engine, Deb's feasibility rules), `cma`
pycma with IPOP restarts on a penalty (the baseline of the ratios), `de` scipy's
`differential_evolution` with its defaults. `solve` starts from the LP optimum restored to
feasibility and polished, so it reaches both targets on every seed after a small fraction of
CMA-ES's evaluations and time; the engine with the `cma` preset needs fewer evaluations than
pycma to reach either; scipy's DE with its defaults does not come within 0.1 % in the budget.
`solve` also runs the branch and bound beside its GA (docs/method.md, section 6.1) and stops
once the gap is proven within 0.1 % (`proven-gap`); the line under the table is its whole
wall time, the proof included, and its time to proof against pycma's time to 0.1 % (which
proves nothing). The UR5 on a light spacecraft is in the next section.""",
    ),
    Section(
        "speed-proof.json",
        "Speed to a proven optimum: `solve` with its branch and bound against CMA-ES (pycma)",
        _json(bench_speed.report, bench_speed.NAME),
        """\
The paper's task again, `solve` as it now ships against pycma alone, in one run (the table
above is of a run before `solve` proved): `solve` runs the branch and bound beside its GA
(docs/method.md, section 6.1) and stops when the proven gap is within 0.1 % (`proven-gap`).
The line under the table is `solve`'s whole wall time, its proof included, and its time to
proof, against pycma's time to within 0.1 % of the best known, which proves nothing.""",
    ),
    Section(
        "proof.json",
        "Proof of the optimum under a binding torque limit (branch and bound)",
        _json(bench_proof.report, bench_proof.NAME),
        """\
`solve --prove` runs the branch and bound over the knot box beside the search (resumed
every 5 generations against the incumbent; the search stops at `proven-gap`): first-order
Taylor models of the torques over each node's box give valid linear cuts added to the
kinematic programme, the node's ranges are tightened and the critical sample's q, v or a
range is split, until the proven bound is within the tolerance
(0.1 %) of the answer or the node budget is spent. The kinematic bound is the LP's alone.
The bound relaxes the limits it does not model (`relaxed`); they do not bind at these
optima. `solve` runs the tree by default on problems like these (one objective, fixed
durations, joint goal, D <= 12, at most 3 joints); `--no-prove` turns it off.""",
    ),
    Section(
        "speed-ur5-light.json",
        "Speed to the optimum on a UR5 on a light spacecraft (D = 24)",
        _json(bench_speed.report, bench_speed.NAME),
        """\
The same bench on `bench/tasks/ur5-light.yaml`, where the LP optimum breaks the base-moment
and attitude limits: `solve` starts from it restored to feasibility and polished, and is
within 0.1 % of the best known on every seed, which neither pycma nor the `cma` engine reaches
in the budget; the engine comes within 1 % on more seeds than pycma. Fewer seeds and methods
than on the paper task, to keep the run short.""",
    ),
    Section(
        "speed-panda-light.json",
        "Speed to the optimum on a Panda on a light spacecraft (D = 28)",
        _json(bench_speed.report, bench_speed.NAME),
        """\
The same on `bench/tasks/panda-light.yaml`, whose LP optimum breaks the base limits too:
`solve` is within 0.1 % of the best known on every seed; pycma does not come within 1 % on
any, the `cma` engine does on every seed.""",
    ),
    Section(
        "reach-ur5.json",
        "End-effector goals: reachable targets for a UR5 on a spacecraft",
        _json(bench_reach.report, bench_reach.NAME),
        """\
Each target is the end pose, in the inertial frame, of a random joint motion that meets
every limit of the config (so a solution is known to exist); the solve knows only the pose
and searches the final joint positions with the knots. The base turns while the arm moves,
so the pose reached depends on the whole path, not on the final joint angles alone. A ratio
below 1 is a smoother motion than the one that made the target.""",
    ),
    Section(
        "reach-panda.json",
        "End-effector goals: reachable targets for a Panda on a spacecraft",
        _json(bench_reach.report, bench_reach.NAME),
        """\
The same on the Panda (seven joints, one redundant: many final configurations reach one
pose).""",
    ),
    Section(
        "reach-planar.json",
        "End-effector goals: reachable targets for the paper's planar robot",
        _json(bench_reach.report, bench_reach.NAME),
        """\
The same on the paper's planar robot and limits, with a position in the plane and one angle
as the target. These targets need large motions (near half-turns of the shoulder), where
the base turns far from the straight path's turn. The misses are listed by target in the
stored file; on target 8, the IK's answer lies a whole turn of the elbow away from the
motion that made the target, and no kinematic motion reaches that answer in time.""",
    ),
    Section(
        "cli.json",
        "Wall time of the commands",
        _json(bench_cli.report, bench_cli.NAME),
        """\
Each command is a fresh process, so its time includes Python's start-up and imports
(`jerkplan --version` alone). `configs/planar2dof.yaml` is the demo (joint-1 torque binding:
bound, GA and polish); on the two spacecraft configs the LP optimum meets every limit and is
returned certified without a search, so `solve` costs about what `bound` does. Wall times
move with the machine's load (the line above the table gives it); the CPU times less.""",
    ),
    Section(
        "pareto.npz",
        "Pareto fronts against pymoo's NSGA-II",
        _pareto,
        """\
One fitness for every method (limits and peaks at the GA's screening resolution), equal
evaluations for `nsga2` and pymoo (every evaluation counted, the initial population
included), every final front judged again exactly before its hypervolume is taken. `front`
is the default multi-objective preset (seeded with the LP optimum and short single-objective
runs, DE variation, the jerk end polished), run at about half the evaluations. Ten seeds
leave wide intervals: a ratio whose interval contains 1 is a tie.""",
    ),
    Section(
        "continuous.json",
        "Limits between the samples: what holding them costs",
        _json(bench_continuous.report, bench_continuous.NAME),
        """\
Every task is solved twice in one process with the same code and seed: **cont**, as shipped
(every limit at every instant), and **grid**, every limit held at the grid samples only (a
benchmark's switch, `bench.bench_continuous.sample_grid_only`). Each answer is re-evaluated
at dense points independently of jerkplan's limit code; a bold overshoot is a limit broken
between the samples. The cost is the share of the continuous-time rule's CPU time that the
grid rule does not spend, of the solve alone and of the whole run (load, solve, write) that a
user of `jerkplan solve` or a sweep's worker waits for. Runs of the same deterministic solves
differ by several points with the machine's load.""",
    ),
    Section(
        "dynamics.json",
        "Batched free-floating dynamics",
        _json(bench_dynamics.report, bench_dynamics.NAME),
        """\
Torques and base reaction for a population of trajectories: the batched numpy path (with a
caller-owned `DynamicsWorkspace`; "fresh" allocates its work arrays on every call) against a
bare loop of `pin.crba` + `pin.nonLinearEffects` on the same samples, a lower bound of any
per-sample loop (it solves nothing and computes no wrench). The workspace matters: without
it, the UR5's batched path is slower than the bare loop.""",
    ),
    Section(
        "motion.json",
        "Figures: the motion picture and its GIF against the overview sheet",
        _json(bench_motion.report, bench_motion.NAME),
        """\
The straight-line baseline knots of the planar demo (one view) and of the UR5 on a
spacecraft (3-D, two views), judged and written once; then the overview sheet (the
baseline), `motion.png` (robot rebuilt from result.json, forward kinematics of every
sample) and `motion.gif` (36 frames, 640 x 400), interleaved. Each GIF frame redraws only
the moving artists over a background rendered once.""",
    ),
    Section(
        "clearance-ur5-light.json",
        "Clearance (UR5): clear at every instant, and what the limit costs",
        _json(bench_clearance.report, bench_clearance.NAME),
        """\
Per seed, three solves side by side in one process: without a clearance limit, with one the
motion never comes near (non-binding), and with one the unconstrained motion breaks
(binding). Every clearance result is checked by code that is not the limit's: a 1 ms scan of
the stand-in distances and coal's mesh distance at each category's closest instant. The
target for the non-binding ratio is at most 1.5x. The per-evaluation costs are of one
trajectory of a GA population: the screen's clearance search against the dynamics every
evaluation of these tasks computes.""",
    ),
    Section(
        "clearance-panda-light.json",
        "Clearance (Panda): clear at every instant, and what the limit costs",
        _json(bench_clearance.report, bench_clearance.NAME),
        "The same measurement as the UR5's, on bench/tasks/panda-light.yaml.",
    ),
    Section(
        "sweep.json",
        "Sweeps: one worker, a pool of two, a Dask cluster of two",
        _json(bench_sweep.report, bench_sweep.NAME),
        """\
One BLAS thread per run on the 2-core machine. The pool's overhead is mostly its start-up
(two fresh processes importing Pinocchio), paid once per sweep; the Dask cluster is started
and warmed outside the clock, as a cluster a user connects to is already running. Two
workers need two free cores: under load from other jobs the speed-ups shrink.""",
    ),
    Section(
        "time.json",
        "Time as a decision: the shortest motion and the jerk-time front",
        _json(bench_time.report, bench_time.NAME),
        """\
Each task with its total free in a range. **reference**: the smallest total, split evenly, at
which the LP optimum of `jerkplan bound --set task.durations=T` meets every limit (judged at
every instant), bisected from a total where the LP is infeasible; **even** and **free**:
`objective: time` with the split even and free (the upper bound, a motion judged feasible);
**LP lower**: the total below which the kinematic limits cannot be met at the even split
(certified where start and goal are at rest); the front (`objective: [segment-peak-sum,
time]`) against a jerk solve at the largest total and the even shortest motion. The checks:
even at most 0.5 % above the reference and, on a kinematic task, not below it by more than
the bisection's tolerance; free no longer than even; at least 20 front points with both ends
within 1 %. Where a dynamic limit binds (the paper's torque and base limits, the UR5's base
moment), the LP optimum is only one motion at each total and the search may meet the limits
at a shorter one: even below the reference is then reported, not failed. The GA's sizes are
options (`--population`, `--generations`, `--ur5-population`, `--ur5-generations`); the
table gives those of the run. The UR5 on a spacecraft is in the next section.""",
    ),
    Section(
        "time-ur5.json",
        "Time as a decision on a UR5 on a spacecraft (D = 24)",
        _json(bench_time.report, bench_time.NAME),
        """\
The same bench on `configs/ur5-spacecraft.yaml` (a 400 kg spacecraft, acceleration, base
force, moment and attitude limits): the LP optimum meets every limit at the longer totals and
breaks the base-moment limit at the shorter ones, where the search can meet it at a shorter
total than the reference's. Run with a smaller GA than the paper's tasks (the table gives its
sizes) to fit a shared, loaded machine: each point of the front and each step of the
shortest-motion search is a full solve of the UR5's free-floating dynamics.""",
    ),
)


def render(results: Path = store.RESULTS) -> str:
    """The page from the stored runs in ``results`` (sections whose file is missing are left
    out, named on stderr)."""
    parts = [INTRO]
    for section in SECTIONS:
        path = results / section.file
        if not path.exists():
            print(f"bench.report: {path} missing, section left out", file=sys.stderr)
            continue
        metadata, table = section.render(path)
        wall = f"; {metadata['wall_s']:.0f} s wall" if "wall_s" in metadata else ""
        parts.append(
            f"## {section.title}\n\n"
            f"```sh\n{metadata['command']}\n```\n\n"
            f"*{store.metadata_line(metadata)}{wall}; stored in "
            f"`bench/results/{section.file}`.*\n\n"
            f"{table}\n\n{section.text}\n"
        )
    return "\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    """Write docs/benchmarks.md when it changed (``--check``: only say whether it would)."""
    parser = argparse.ArgumentParser(prog="python -m bench.report", description=__doc__)
    parser.add_argument("--output", type=Path, default=PAGE)
    parser.add_argument("--check", action="store_true", help="exit 1 if the page is stale")
    args = parser.parse_args(argv)
    text = render()
    output: Path = args.output
    current = output.read_text(encoding="utf-8") if output.exists() else None
    if current == text:
        print(f"{output}: unchanged")
        return 0
    if args.check:
        print(f"{output}: stale, run python -m bench.report")
        return 1
    store.atomic_write_text(output, text)
    print(f"{output}: written")
    return 0


if __name__ == "__main__":
    sys.exit(main())
