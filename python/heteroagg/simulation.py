"""Monte Carlo population simulation (SPEC §6–§8): configuration, chunked runs with progress,
checkpoints and resume, results as polars DataFrames, parallel realizations.

Units: the public API is SI (radius in m, shear rate in 1/s, times in s, volumes in m³). The
particle coordinates and the cluster radii (``r_outer``, ``r_g``) in the snapshot tables, and the
offsets in the events table, are in units of the primary radius a, as SPEC §4 sets up the
encounters.

Checkpoints are the engine's own checksummed binary format (no pickle), written atomically; a
resumed run is bit-for-bit the uninterrupted one (except the informative timing columns of the
events, :data:`TIMING_COLUMNS`; :func:`without_timings` drops them). The engine runs in chunks
(``Simulation.chunk_events`` encounters or ``Simulation.chunk_seconds`` of wall time, at least
one encounter) with the GIL released; progress updates and periodic checkpoints are handled
between chunks. Ctrl-C is honoured within one DEM step or one dart view of a snapshot analysis
(the calling thread polls for signals every 50 ms while the engine works): the checkpoint holds
the state after the last completed encounter. An SD-DEM encounter in progress is suspended
rather than discarded: its integrator state goes into the checkpoint as well, and a resumed run
continues it from there, bit for bit as if it had not stopped. The same happens when
``wall_time_limit`` falls inside an encounter, so a limit shorter than one encounter still makes
progress from session to session (other models re-run the stopped encounter exactly). """

from __future__ import annotations

import dataclasses
import json
import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import polars as pl

from heteroagg import _core
from heteroagg.config import (
    DEFAULT_ENCOUNTER_TOLERANCE,
    ENCOUNTER_MODELS,
    PLATEAU_FIELDS,
    PhysicalParams,
    SimulationConfig,
    _is_int,
    _is_real,
    _real,
)

__all__ = [
    "ENCOUNTER_MODELS",
    "OUTCOMES",
    "SimulationConfig",
    "Simulation",
    "SimulationResult",
    "TIMING_COLUMNS",
    "read_checkpoint",
    "run_realizations",
    "snapshot_seed",
    "without_timings",
]

log = logging.getLogger(__name__)

#: Outcome labels of the events table, by engine code 0, 1, 2.
OUTCOMES = ("aggregated", "missed", "timeout")
#: The informative columns of the events table that a rerun does not repeat (seconds).
TIMING_COLUMNS = ("wall_time", "cpu_time")


def without_timings(table: pl.DataFrame) -> pl.DataFrame:
    """``table`` without the :data:`TIMING_COLUMNS` it has: the part of an events table that
    the same seed and configuration repeat exactly."""
    return table.drop(TIMING_COLUMNS, strict=False)


#: Engine sentinel for "no product aggregate".
_NO_ID = np.iinfo(np.uint64).max


@dataclass(frozen=True)
class _FallbackParams:
    """Minimal physical parameters for results whose stored parameters do not fit
    ``PhysicalParams`` (or hold only these two): radius a (m) and shear rate γ̇ (1/s)."""

    radius: float = 500e-9
    shear_rate: float = 10.0

    def to_dict(self) -> dict[str, float]:
        return dataclasses.asdict(self)


def _default_params() -> Any:
    return PhysicalParams()


def _params_to_dict(params: Any) -> dict[str, Any]:
    if hasattr(params, "to_dict"):
        d = dict(params.to_dict())
    elif dataclasses.is_dataclass(params):
        d = dataclasses.asdict(params)
    else:
        d = {"radius": params.radius, "shear_rate": params.shear_rate}
    for name in ("radius", "shear_rate"):
        d[name] = _real(f"params.{name}", d.get(name, getattr(params, name, None)), 0.0)
    return d


def _params_from_dict(d: dict[str, Any]) -> Any:
    if set(d) != {"radius", "shear_rate"}:
        try:
            if hasattr(PhysicalParams, "from_dict"):
                return PhysicalParams.from_dict(d)
            return PhysicalParams(**d)
        except (TypeError, ValueError):
            log.warning("stored physical parameters do not fit PhysicalParams; using radius "
                        "and shear rate only")
    return _FallbackParams(radius=float(d["radius"]), shear_rate=float(d["shear_rate"]))


#: Default contact tolerance of the snapshot analysis per model, in units of a.
_MODEL_CONTACT_GAP = {"sd-dem": 0.0, "ballistic": 1e-9}


def snapshot_seed(seed: int, snapshot: int) -> int:
    """Seed of the dart streams used for the φ_A of snapshot ``snapshot`` of the realization
    ``seed`` (pass it as ``seed=`` to :func:`heteroagg.analysis.analyse_clusters` on that
    snapshot's particles to reproduce the stored values)."""
    return int(_core.mc_snapshot_seed(int(seed), int(snapshot)))


def _core_config(config: SimulationConfig, params_dict: dict[str, Any]) -> dict[str, Any]:
    d = config.to_dict()
    for key in ("checkpoint_every",) + PLATEAU_FIELDS:  # Python-side only
        d.pop(key)
    gap = d.pop("contact_gap")
    d["contact_gap"] = (_MODEL_CONTACT_GAP[config.encounter_model] if gap is None
                        else float(gap) / params_dict["radius"])
    a_gap = d["contact_gap"]
    if a_gap <= -2.0:
        raise ValueError(f"contact_gap: must be > -2 radius, got {gap!r} m")
    d["shear_rate"] = params_dict["shear_rate"]
    d["radius"] = params_dict["radius"]
    tol = d.pop("encounter_tolerance")
    # The tolerance enters the run identity only when it is not the default, so that runs and
    # checkpoints made before the field existed keep their identity.
    model = params_dict if tol == DEFAULT_ENCOUNTER_TOLERANCE else {
        **params_dict, "encounter_tolerance": tol}
    d["model_params"] = json.dumps(model, sort_keys=True)
    d["physical"] = {k: float(v) for k, v in params_dict.items() if _is_real(v)}
    d["physical"]["encounter_tolerance"] = float(tol)
    d["meta"] = json.dumps({"config": config.to_dict(), "params": params_dict}, sort_keys=True)
    return d


def _outcome_labels(codes: np.ndarray) -> np.ndarray:
    """The engine's outcome codes (0, 1, 2) as the names of ``OUTCOMES``."""
    return np.asarray(OUTCOMES)[codes.astype(np.intp)]


def _tables_to_frames(tables: dict[str, dict[str, np.ndarray]]) -> dict[str, pl.DataFrame]:
    ts = pl.DataFrame(tables["timeseries"])
    ev = dict(tables["events"])
    outcome = pl.Series("outcome", _outcome_labels(ev["outcome"]), dtype=pl.Enum(OUTCOMES))
    product = pl.Series("id_product", ev["id_product"], dtype=pl.UInt64)
    product = pl.select(pl.when(product == _NO_ID).then(None).otherwise(product)
                        .alias("id_product")).to_series()
    ev["outcome"] = outcome
    ev["id_product"] = product
    events = pl.DataFrame(ev)
    clusters = pl.DataFrame(tables["clusters"])
    pt = dict(tables["particles"])
    pt["type"] = pt.pop("kind")
    particles = pl.DataFrame(pt).select(["snapshot", "id", "index", "type", "x", "y", "z"])
    return {"timeseries": ts, "events": events, "clusters": clusters, "particles": particles}


@dataclass
class SimulationResult:
    """Output of one realization (SPEC §7).

    Attributes
    ----------
    timeseries : every ``sample_every`` encounters (and the final state once the run is
        complete): encounter, strain (γ̇t), time (s),
        aggregation_events, n_aggregates, volume (ΔV, m³), mean_size (⟨P⟩, number average),
        monomer_a, monomer_b (normalised by n_A0/ΔV0, n_B0/ΔV0), small (2 ≤ P < 10) and large
        (P ≥ 10) cluster concentrations normalised by N0/ΔV0.
    events : one row per encounter: encounter, time (s), strain, id_i, id_j, size_i, size_j,
        n_a_i, n_b_i, n_a_j, n_b_j, offset_x, offset_y (units of a), outcome
        ("aggregated"/"missed"/"timeout"), id_product (merged id or null), steps,
        encounter_strain, wall_time (s, not reproducible), cpu_time (s: CPU time of the thread
        that ran the encounter, its wall time less pauses and core sharing; not reproducible;
        NaN for encounters from checkpoints of format version 2).
    clusters : snapshots every ``snapshot_every`` encounters of clusters with P ≥ 2: snapshot,
        encounter, id, size (P), n_a, n_b, r_outer, r_g (units of a), n_c_minority (mean
        contacts per B), theta_mean, theta_std (θ_ABA, degrees), n_theta (ABA triples), phi_a
        (paper's dart method), phi_a_accessible (probe-accessible surface); NaN where undefined.
        Rows of a snapshot are in increasing id.
    particles : coordinates of the snapshot clusters relative to their centre of mass (units of
        a): snapshot, id, index, type (0 = A, 1 = B), x, y, z.
    config, seed, params : the configuration, its seed and the physical parameters (dict, SI).
    stop_reason : "strain_end", "max_encounters", "plateau" (``stop_at_plateau``),
        "wall_time_limit" (incomplete) or None.
    """

    timeseries: pl.DataFrame
    events: pl.DataFrame
    clusters: pl.DataFrame
    particles: pl.DataFrame
    config: SimulationConfig
    params: dict[str, Any] = field(default_factory=dict)
    stop_reason: str | None = None

    @property
    def seed(self) -> int:
        return self.config.seed

    def __repr__(self) -> str:
        ts = self.timeseries
        last = ts.row(-1, named=True) if ts.height else {"strain": 0.0, "mean_size": 1.0}
        return (f"SimulationResult(x_a={self.config.x_a}, n_particles={self.config.n_particles}, "
                f"seed={self.seed}, model={self.config.encounter_model!r}, "
                f"encounters={self.events.height}, strain={last['strain']:.6g}, "
                f"mean_size={last['mean_size']:.4g}, stop_reason={self.stop_reason!r})")

    @property
    def complete(self) -> bool:
        """True if the realization reached its end (strain_end, max_encounters or, with
        ``stop_at_plateau``, the plateau)."""
        return self.stop_reason in ("strain_end", "max_encounters", "plateau")

    #: What :meth:`plot` draws: the plotting function of :mod:`heteroagg.plots` per name.
    PLOTS = {"mean_size": "plot_mean_size", "monomer_decay": "plot_monomer_decay",
             "size_classes": "plot_size_classes", "capture": "plot_capture_fraction",
             "mass_radius": "plot_mass_radius", "coordination": "plot_coordination",
             "angle": "plot_three_particle_angle", "surface": "plot_surface_composition",
             "clusters": "plot_cluster_gallery", "budget": "plot_aggregation_budget",
             "capture_surface": "plot_capture_by_surface"}

    def plot(self, kind: str = "mean_size", ax=None, **kwargs: Any):
        """Draw this realization: ``kind`` is one of :attr:`PLOTS` (⟨P⟩ against γ̇t by
        default; paper Figs 4–10, the capture fraction and the mass–radius fit), drawn by the
        function of :mod:`heteroagg.plots` it names, with ``kwargs`` passed on. Returns its
        Axes (a Figure for "size_classes" and "clusters", which draw several panels)."""
        if kind not in self.PLOTS:
            raise ValueError(f"kind: must be one of {sorted(self.PLOTS)}, got {kind!r}")
        from heteroagg import plots

        fn = getattr(plots, self.PLOTS[kind])
        if kind in ("size_classes", "clusters"):
            if ax is not None:
                raise ValueError(f"ax: {kind!r} draws a figure of several panels; no ax")
            return fn(self, **kwargs)
        return fn(self, ax=ax, **kwargs)

    def write_parquet(self, directory: str | os.PathLike[str]) -> Path:
        """Write one parquet file per table into ``directory`` (created if needed), each
        written atomically, with config, seed, params and package version in the Parquet
        key-value metadata. Returns the directory."""
        from heteroagg.io import write_results

        return write_results(self, directory)


def _result_from_tables(tables: dict, config: SimulationConfig, params_dict: dict,
                        stop_reason: str | None) -> SimulationResult:
    frames = _tables_to_frames(tables)
    return SimulationResult(config=config, params=params_dict, stop_reason=stop_reason, **frames)


class Simulation:
    """One Monte Carlo realization (SPEC §6).

    ``params`` supplies the physical parameters in SI units (needs attributes ``radius`` in m and
    ``shear_rate`` in 1/s; default ``heteroagg.config.PhysicalParams()``, Table 1).
    """

    #: Encounters per engine call between Python-side checks (progress, Ctrl-C, checkpoints).
    chunk_events = 2000
    #: Wall seconds per engine call.
    chunk_seconds = 0.25

    def __init__(self, config: SimulationConfig, params: Any = None) -> None:
        if not isinstance(config, SimulationConfig):
            raise ValueError(f"config: expected SimulationConfig, got {type(config).__name__}")
        self.config = config
        self.params = _default_params() if params is None else params
        self._params_dict = _params_to_dict(self.params)
        self._core_config = _core_config(config, self._params_dict)

    @classmethod
    def from_checkpoint(cls, checkpoint: str | os.PathLike[str]) -> Simulation:
        """The simulation (configuration and physical parameters) stored in a checkpoint file.
        Raises ValueError for a file that is not a usable heteroagg checkpoint."""
        stored = _core.mc_checkpoint_config(os.fspath(checkpoint))
        try:
            meta = json.loads(stored["meta"])
            config = SimulationConfig.from_dict(meta["config"])
            params = _params_from_dict(meta["params"])
        except (KeyError, TypeError, json.JSONDecodeError) as exc:
            raise ValueError(f"checkpoint: no usable configuration metadata ({exc})") from exc
        return cls(config, params)

    @classmethod
    def resume(cls, checkpoint: str | os.PathLike[str], progress: bool = False,
               callback: Callable[[dict], None] | None = None) -> SimulationResult:
        """Continue a run from a checkpoint file to its original end."""
        return cls.from_checkpoint(checkpoint).run(progress=progress, checkpoint=checkpoint,
                                                   resume=True, callback=callback)

    def _engine(self, checkpoint: Path | None, resume: bool) -> Any:
        if resume:
            if checkpoint is None:
                raise ValueError("checkpoint: resume=True needs a checkpoint path")
            if checkpoint.exists():
                log.info("resuming from %s", checkpoint)
                return _core.McEngine.load(os.fspath(checkpoint), self._core_config)
            log.info("no checkpoint at %s; starting a new run", checkpoint)
        return _core.McEngine(self._core_config)

    def run(self, progress: bool = False, checkpoint: str | os.PathLike[str] | None = None,
            resume: bool = False, callback: Callable[[dict], None] | None = None
            ) -> SimulationResult:
        """Run the realization to its end and return the result.

        progress : show a tqdm bar (encounters, strain, ⟨P⟩, rate, ETA). Without it, every
            periodic checkpoint logs the same figures at INFO level (logger
            ``heteroagg.simulation``). With ``stop_at_plateau`` the ETA is that of the plateau:
            the growth rate relative to its peak, the soonest the test could pass and the engine
            time to get there at the current cost (:func:`heteroagg.analysis.plateau_eta`).
        checkpoint : file for periodic (every ``checkpoint_every`` s), final and Ctrl-C
            checkpoints; written atomically (its directory is created if needed).
        resume : continue from ``checkpoint`` if it exists (the stored configuration must
            match; a corrupt or mismatched file raises ValueError).
        callback : called with the progress dict after every chunk.

        On KeyboardInterrupt a checkpoint is written (if a path is given) and the exception is
        re-raised. If ``wall_time_limit`` is reached the partial result is returned with
        ``stop_reason == "wall_time_limit"`` after writing the checkpoint. With
        ``stop_at_plateau`` the engine is advanced at most to the next time-series sample per
        call, and the plateau test runs on every new sample.
        """
        ck = Path(checkpoint) if checkpoint is not None else None
        if ck is not None:
            # Fail (or create the directory) now, not after hours of work at the first write.
            ck.parent.mkdir(parents=True, exist_ok=True)
        engine = self._engine(ck, resume)
        engine.reset_session_clock()
        bar = None
        if progress:
            from tqdm.auto import tqdm

            # With stop_at_plateau the end is the plateau, not strain_end: the postfix then
            # gives the projection instead of tqdm's time to strain_end.
            remaining = "" if self.config.stop_at_plateau else "<{remaining}"
            bar = tqdm(total=self.config.strain_end, unit="γ̇t", desc="MC",
                       bar_format="{l_bar}{bar}| {n:.4g}/{total:.4g} γ̇t [{elapsed}"
                                  + remaining + "{postfix}]")
        last_ck = time.monotonic()
        t_start = time.monotonic()
        p0 = engine.progress()
        plateau = _PlateauStop(self.config) if self.config.stop_at_plateau else None
        status = "paused"
        if p0["done"] is None and plateau is not None and plateau.reached(engine):
            status = "plateau"
        try:
            while status == "paused":
                events = self.chunk_events
                if plateau is not None:  # stop exactly at the next sample
                    every = self.config.sample_every
                    events = min(events, every - engine.progress()["encounters"] % every)
                status = engine.advance(events, self.chunk_seconds)
                if status == "paused" and plateau is not None and plateau.reached(engine):
                    status = "plateau"
                p = engine.progress()
                if bar is not None:
                    rate = (p["encounters"] - p0["encounters"]) / max(
                        time.monotonic() - t_start, 1e-9)
                    bar.n = min(p["strain"], self.config.strain_end)
                    growth = plateau.describe(engine) if plateau is not None else ""
                    bar.set_postfix_str(f"enc={p['encounters']} ⟨P⟩={p['mean_size']:.3g} "
                                        f"{rate:.3g} enc/s{growth}", refresh=False)
                    bar.refresh()
                if callback is not None:
                    callback(p)
                if ck is not None and time.monotonic() - last_ck >= self.config.checkpoint_every:
                    engine.save_checkpoint(os.fspath(ck))
                    last_ck = time.monotonic()
                    # Without a bar (batch jobs, logs) the checkpoints are the progress report.
                    log.log(logging.DEBUG if bar is not None else logging.INFO,
                            "encounter %d, γ̇t = %.6g, <P> = %.4g, %.3g enc/s%s; checkpoint %s",
                            p["encounters"], p["strain"], p["mean_size"],
                            (p["encounters"] - p0["encounters"])
                            / max(time.monotonic() - t_start, 1e-9),
                            plateau.describe(engine) if plateau is not None else "", ck)
        except KeyboardInterrupt:
            if ck is not None:
                engine.save_checkpoint(os.fspath(ck))
                log.warning("interrupted at encounter %d; checkpoint written to %s",
                            engine.progress()["encounters"], ck)
            else:
                log.warning("interrupted; no checkpoint path given, progress not saved")
            raise
        finally:
            if bar is not None:
                bar.close()
        if status == "plateau":
            plateau.announce()
        if ck is not None:
            engine.save_checkpoint(os.fspath(ck))
        p = engine.progress()
        log.info("run %s after %d encounters, strain %.6g, <P> = %.4g", status,
                 p["encounters"], p["strain"], p["mean_size"])
        return _result_from_tables(engine.tables(), self.config, self._params_dict, status)


class _PlateauStop:
    """The plateau test of ``stop_at_plateau`` on the engine's time series, run once per new
    sample."""

    ETA_EVERY = 30.0
    """Seconds between two projections in the progress text (one costs ~0.1 s at 10⁴
    encounters: all events are read)."""

    def __init__(self, config: SimulationConfig) -> None:
        self.config = config
        self.samples = -1
        self.onset: float | None = None
        self.strain = 0.0
        self.relative: float | None = None
        self.eta_at: float | None = None
        self.eta = ""

    def reached(self, engine: Any) -> bool:
        from heteroagg.analysis import _flat_continuation_onset, _onset, relative_growth_rate

        ts = engine.timeseries()
        n = len(ts["strain"])
        if n == self.samples:
            return False
        self.samples = n
        if n < 3:
            return False
        c = self.config
        # plateau_reached: one growth-rate pass serves its first half (plateau_onset) and the
        # progress text; the flat continuation, its second half, runs only where that passes
        si, rel = relative_growth_rate(ts, c.plateau_window)
        self.strain = float(ts["strain"][-1])
        self.onset = _onset(si, rel, c.plateau_fraction, self.strain, c.plateau_hold)
        if self.onset is not None:
            self.onset = _flat_continuation_onset(ts, c.plateau_fraction, c.plateau_window,
                                                  hold=c.plateau_hold)
        self.relative = float(rel[-1]) if rel.size else None
        return self.onset is not None

    def describe(self, engine: Any = None) -> str:
        """Progress text: the last full window's growth rate relative to its peak and, given
        the engine, the soonest the test could pass, the engine time to get there
        (:func:`heteroagg.analysis.plateau_eta`) and the aggregations of the last window
        against those the test tolerates (:func:`heteroagg.analysis.aggregation_budget`);
        recomputed at most every ``ETA_EVERY`` s."""
        if self.relative is None:
            return ""
        text = f" growth {self.relative:.2f}×peak"
        if engine is not None and self.onset is None:
            now = time.monotonic()
            if self.eta_at is None or now - self.eta_at >= self.ETA_EVERY:
                self.eta_at = now
                self.eta = self._eta(engine)
            text += self.eta
        return text

    def _eta(self, engine: Any) -> str:
        from heteroagg.analysis import aggregation_budget, plateau_eta

        tables = engine.tables()
        ev = tables["events"]
        if len(ev["strain"]) == 0:
            return ""
        events = {"strain": ev["strain"], "wall_time": ev["wall_time"],
                  "cpu_time": ev["cpu_time"], "outcome": _outcome_labels(ev["outcome"])}
        c = self.config
        ts = tables["timeseries"]
        eta = plateau_eta(ts, events, c.plateau_fraction, c.plateau_window, c.plateau_hold)
        if eta is None:
            return ""
        text = f", plateau ≥ γ̇t {eta.projection.reported_at:.4g}"
        if eta.cost is not None:
            h = eta.seconds / 3600.0
            text += f" in ≥ {h:.2g} h" if h >= 1 else f" in ≥ {eta.seconds / 60:.2g} min"
        try:  # the aggregations of the last window against what the test tolerates
            b = aggregation_budget(ts, events, c.plateau_fraction, c.plateau_window)
        except ValueError:
            return text
        return text + f" (aggregations per window {b.recent}, test allows {b.allowed:.2g})"

    def announce(self) -> None:
        c = self.config
        log.info("plateau of <P> from γ̇t = %.6g (rate ≤ %g of its peak over windows of %g, "
                 "held %g); stopping at γ̇t = %.6g", self.onset, c.plateau_fraction,
                 c.plateau_window, c.plateau_hold, self.strain)


def run_realizations(config: SimulationConfig, seeds: Any, params: Any = None,
                     threads: int | None = None) -> list[SimulationResult]:
    """Run one independent realization per seed in parallel (Rust rayon pool of ``threads``
    threads, all cores if None; the GIL is released). Each realization is sequential and a pure
    function of (seed, config), so the results do not depend on ``threads``.
    ``config.seed`` is replaced by each seed; ``params`` as for :class:`Simulation` (SI)."""
    if not isinstance(config, SimulationConfig):
        raise ValueError(f"config: expected SimulationConfig, got {type(config).__name__}")
    seeds = list(seeds)
    if not seeds or not all(_is_int(s) and 0 <= s < 2**64 for s in seeds):
        raise ValueError("seeds: must be a non-empty sequence of integers in [0, 2**64)")
    if threads is not None and (not _is_int(threads) or threads < 1):
        raise ValueError(f"threads: must be None or an integer ≥ 1, got {threads!r}")
    if config.stop_at_plateau:
        raise ValueError("stop_at_plateau: not available in run_realizations, whose runs stay "
                         "in Rust; use Simulation(config).run() per seed or heteroagg.sweep")
    params = _default_params() if params is None else params
    params_dict = _params_to_dict(params)
    core = _core_config(config, params_dict)
    tables = _core.mc_run_realizations(core, [int(s) for s in seeds], threads)
    return [_result_from_tables(t, config.replace(seed=int(s)), params_dict, t.pop("stop_reason"))
            for s, t in zip(seeds, tables, strict=True)]


def read_checkpoint(checkpoint: str | os.PathLike[str]) -> tuple[SimulationResult, dict]:
    """The state stored in a checkpoint, without running anything: the result so far (its
    ``stop_reason`` is the reason of a completed run, ``"plateau"`` for a run with
    ``stop_at_plateau`` whose time series passes the test, else ``"checkpoint"``) and the engine's
    progress counters (encounters, strain, mean_size, n_aggregates, largest, aggregation_events,
    doublings, done, pending_cpu_time; exact, where the time series holds samples only).
    Raises ValueError for a missing, corrupt or foreign file."""
    path = Path(checkpoint)
    if not path.is_file():
        raise ValueError(f"checkpoint: no file {path}")
    sim = Simulation.from_checkpoint(path)
    engine = _core.McEngine.load(os.fspath(path), sim._core_config)
    progress = dict(engine.progress())
    reason = progress["done"]
    if reason is None and sim.config.stop_at_plateau and _PlateauStop(sim.config).reached(engine):
        reason = "plateau"
    result = _result_from_tables(engine.tables(), sim.config, sim._params_dict,
                                 reason or "checkpoint")
    return result, progress
