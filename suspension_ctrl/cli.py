"""Command line: ``suspension-ctrl`` (also ``python -m suspension_ctrl``).

``suspension-ctrl spectrum --model sdof --ratio LIST --zeta LIST --format json``
prints one row per grid point with the keys ``model``, ``damper``, ``method``,
``ratio``, ``zeta``, ``alpha`` (``null`` for the linear damper), ``peak_acceleration``
(over ``wn^2 hb``), ``peak_displacement`` and ``peak_relative_displacement`` (over
``hb``), and for each of these three quantities ``primary_<q>`` and ``residual_<q>``
(largest magnitude during and after the bump) and ``peak_time_<q>``,
``primary_time_<q>``, ``residual_time_<q>`` (in units of ``tp``).

``LIST`` is ``a,b,c`` or ``start:stop:n`` (``n`` log-spaced points).
``--method short-bump|long-bump`` gives the same keys from the approximate laws of
:mod:`suspension_ctrl.analysis.approximations` (without the primary/residual split);
``--method rk4-thesis`` reads the peaks off fixed-step RK4 samples.

``suspension-ctrl spectrum --model quarter-car --ratio LIST --zeta LIST
--mass-ratio M --stiffness-ratio K`` (defaults 0.1 and 10): rows add
``peak_unsprung_acceleration``, ``mass_ratio``, ``stiffness_ratio`` and
``min_tyre_force`` (most negative dynamic tyre force over ``kt hb``); accelerations are
over ``wn1^2 hb`` with ``wn1^2 = ks kt / ((ks + kt) ms)``, ``ratio`` is ``w / wn1``,
``peak_relative_displacement`` is the suspension travel and ``peak_displacement`` the
sprung mass's.

``suspension-ctrl spectrum --damper jounce-rebound|switched --alpha LIST`` sweeps the
bi-state dampers (SDOF or quarter car): ``zeta`` is the rebound damping ratio
(``jounce-rebound``, jounce ``alpha`` times it) or the ratio after the bump
(``switched``, ``alpha`` times it on the bump); rows carry ``alpha`` and ``switches_on_bump``
(damper switches while the wheel is on the bump), normalised by the linear system's ``wn``.

``suspension-ctrl limit --ratio R --rattle D --format json`` prints
``{"ratio", "rattle", "min_peak_acceleration"}``: the least peak acceleration (over
``wn^2 hb``) that any force between base and mass can achieve with ``|z| <= D hb``.
``suspension-ctrl limit --semi-active --ratio R --rattle D --zeta-min A --zeta-max B
--format json`` prints ``{"ratio", "rattle", "zeta_min", "zeta_max",
"min_peak_acceleration", "upper_bound", "lower_bound"}`` (over ``wn^2 hb``): the SDOF
keeps its spring and the damper's ratio ``zeta(t)`` may be any history in ``[A, B]``
(:mod:`suspension_ctrl.analysis.semi_active`); ``min_peak_acceleration`` is the
``upper_bound``, an exactly simulated history keeping ``|z| <= D hb``, and
``lower_bound`` the grid-converged mixed-integer programme's. ``--zeta-min`` and
``--zeta-max`` are refused without ``--semi-active``.

``suspension-ctrl control --law skyhook|groundhook|hybrid --model MODEL.json --bump
versed-sine:LENGTH:HEIGHT --speed LIST --damping-min CMIN --damping-max CMAX [--gain G]
--format json`` replaces every damper of the model by the on-off law
(:mod:`suspension_ctrl.hybrid.control`) and prints the rows of ``peaks --model`` plus
``"law"``, ``"switches"``, ``"switches_on_bump"`` and ``"sliding"`` (Filippov's solution
where the trajectory slides on a switching surface).

``suspension-ctrl fit-damper RIG.csv [RIG2.csv ...] [--regions-per-side N] --format json``
fits one continuous piece-wise linear damper to rig records (CSV: ``time`` [s],
``displacement`` [mm], ``force`` [N] by default; ``--columns time=t,...``,
``--displacement-unit mm|m``, ``--force-unit N|kN``) and prints ``{"breakpoints",
"coefficients", "units": {"velocity": "mm/s", "coefficient": "N s/mm"},
"rms_residual", ...}`` with the standard errors, coefficients from the most negative
velocity region to the most positive.

``suspension-ctrl fit-ride RECORDS... --bump trapezoid:0.45:0.06 --format json`` reads
one ride record per run (CSV: ``time`` [s], ``front_body``, ``front_axle``,
``rear_body``, ``rear_axle`` [m/s^2, or g with ``--unit g``], ``pulses``; renamed
with ``--columns``), takes each run's speed from its pulses (``--pulses-per-metre``)
or ``--speed`` [m/s], and prints ``{"runs": [{"file", "speed", "front": {...},
"rear": {...}}], "fit": {"front": {"body_frequency_hz", "damping_ratio",
"wheel_hop_frequency_hz", ...}, "rear": {...}}}`` in SI units with standard errors
(``<key>_stderr``). ``--bump`` is ``trapezoid:LENGTH:HEIGHT[:TOP]`` (TOP the flat top,
default LENGTH/3) or ``versed-sine:LENGTH:HEIGHT`` [m].

``suspension-ctrl peaks --mass M --stiffness K --damping C --height H --length L
--speed LIST`` prints physical peaks (SI units) at each speed.

``suspension-ctrl peaks --model MODEL.json --bump versed-sine:LENGTH:HEIGHT|
trapezoid:LENGTH:HEIGHT[:TOP] --speed LIST --format json`` prints one row per speed,
``{"speed", "peak_<output>", "peak_time_<output>", ...}`` for every output the model
declares (SI; times in s from the wheel at position 0 reaching the bump; the largest
magnitude over all time, one-sided limits at the input's corners included, exact).
MODEL.json is an ``sdof``, ``quarter-car``, ``half-car`` or ``state-space`` model
(:mod:`suspension_ctrl.files`); a damper given instead of a damping coefficient
is solved by the hybrid layer.

``peaks --model ... --tyre disc:RADIUS|patch:LENGTH`` drives the model by the effective
road a rigid disc of radius RADIUS, or the mean over the whole contact length LENGTH, follows
over the bump (:mod:`suspension_ctrl.roads.envelope`, sampled within 1e-6 of the bump's
height), solved by the same exact engines; times stay measured from the wheel centre
reaching the bump's start. ``--tyre point`` (the default) is point contact.

``suspension-ctrl random-road --model MODEL.json --class A..H | --roughness GD_N0
[--waviness 2] --speed LIST --format json`` prints one row per speed, ``{"speed",
"class", "roughness" (m^3), "waviness", "rms_<output>" ..., "weighted_rms_body_acceleration"}``:
each r.m.s. the exact standard deviation of the output's dynamic part on the ISO 8608
road (Lyapunov and Sylvester equations for ``w = 2``, frequency integration otherwise,
:mod:`suspension_ctrl.analysis.random_response`),
the last weighted by Wk; an output of infinite variance has no key and its reason goes
to stderr.

``suspension-ctrl effective-road --bump versed-sine:LENGTH:HEIGHT|trapezoid:LENGTH:HEIGHT[:TOP]
--tyre disc:RADIUS|patch:LENGTH|point --position LIST --format json`` prints one row per
position, ``{"position", "height"}``: the wheel centre's position from the bump's start
[m] (negative before it) and the effective road's height [m] there (a disc: its centre's
height above the undisturbed road minus RADIUS, 0 on the flat road).

``suspension-ctrl weighting --name Wk|Wd|Wf|Wc|We|Wj|Wb --frequency LIST --format json``
prints one row per frequency, ``{"frequency", "magnitude", "phase"}``: the analogue
frequency weighting of ISO 2631-1 (BS 6841 for Wb) at that frequency [Hz], its
magnitude and its phase [degrees, in (-180, 180]] (:mod:`suspension_ctrl.comfort`).

``suspension-ctrl comfort RECORD.csv [RECORD2.csv ...] --channel NAME [--weighting Wk]
--format json`` prints one row per file, ``{"file", "channel", "weighting", "duration",
"a_w", "vdv", "mtvv", "crest_factor", "comfort"}``: the record (CSV: ``time`` [s] and the
channel [m/s^2, or g with ``--unit g`` or a ``[g]`` header]; renamed with ``--columns
time=t,NAME=col``) weighted in the frequency domain (``--weighting none``: unweighted),
its duration ``N dt`` [s], r.m.s. [m/s^2], VDV [m/s^1.75], MTVV (1 s running r.m.s.)
[m/s^2], crest factor and the ISO 2631-1 Annex C comfort label.

``spectrum`` and ``peaks`` take ``--workers N`` (``N`` local processes) or
``--scheduler tcp://HOST:PORT`` (a Dask cluster, with the ``distributed`` extra) and
print exactly the serial run's rows (:mod:`suspension_ctrl.sweep`). Each of their rows
has ``"status": "ok"``, or ``"status": "failed"`` with ``"message"`` (its values
``null``) where that point's solution failed; the exit status is then 1.

A bad value prints one line ``suspension-ctrl: error: ...`` on stderr and exits 2.
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import dataclasses
import io
import json
import math
import os
import re
import sys
from collections.abc import Iterator, Sequence
from typing import Any, NoReturn

import numpy as np

from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.rows import Rows

PROG = "suspension-ctrl"
#: Largest number of values in one LIST.
MAX_POINTS = 100_000


#: The frequency weightings ``weighting`` and ``comfort`` offer
#: (:data:`suspension_ctrl.comfort.weighting.WEIGHTINGS`, not imported here).
_WEIGHTING_NAMES = ("Wk", "Wd", "Wf", "Wc", "We", "Wj", "Wb")


class _Parser(argparse.ArgumentParser):
    """Argument parser whose errors are one line on stderr and exit status 2."""

    def error(self, message: str) -> NoReturn:
        raise _UsageError(message)


class _UsageError(Exception):
    pass


def parse_list(name: str, text: str) -> np.ndarray:
    """Parse ``a,b,c`` or ``start:stop:n`` (``n`` log-spaced points) into an array.

    Raises
    ------
    ParameterError
        Naming the option ``name`` and the offending text.
    """
    text = text.strip()
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            start, stop, n_text = float(parts[0]), float(parts[1]), parts[2].strip()
            if not n_text.isdigit() or not 1 <= int(n_text) <= MAX_POINTS:
                raise ParameterError(
                    f"`{name}`: the point count in start:stop:n must be an integer in "
                    f"[1, {MAX_POINTS}], got {n_text!r}"
                )
            if not (start > 0 and stop > 0 and math.isfinite(start) and math.isfinite(stop)):
                raise ParameterError(
                    f"`{name}`: start:stop:n is log-spaced, so start and stop must be finite "
                    f"and > 0, got {text!r}"
                )
            return np.geomspace(start, stop, int(n_text))
        parts = text.split(",")
        if any(p.strip() == "" for p in parts):
            raise ValueError
        return np.array([float(p) for p in parts])
    except ParameterError:
        raise
    except ValueError:
        raise ParameterError(
            f"`{name}`: expected a,b,c or start:stop:n, got {text!r}"
        ) from None


def _parallel_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--workers", default=None, metavar="N",
                        help="solve the sweep on N local processes (default: in this one); "
                        "the rows are the same")
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:PORT",
                        help="solve the sweep on a Dask cluster (needs the distributed "
                        "extra: pip install 'suspension_ctrl[distributed]')")


#: Seconds to wait for a Dask scheduler to answer.
SCHEDULER_TIMEOUT = 5.0


@contextlib.contextmanager
def _executor(args: argparse.Namespace) -> Iterator[object]:
    """The executor that ``--workers`` or ``--scheduler`` asks for (``None``: serial)."""
    workers = getattr(args, "workers", None)
    address = getattr(args, "scheduler", None)
    if workers is not None and address is not None:
        raise ParameterError("`--workers`, `--scheduler`: give one of them, not both")
    if workers is not None:
        text = workers.strip()
        if not text.isdigit() or int(text) < 1:
            raise ParameterError(f"`--workers`: must be an integer >= 1, got {workers!r}")
        yield int(text)
        return
    if address is None:
        yield None
        return
    if not re.fullmatch(r"(?:[a-z][a-z0-9+.-]*://)?\[?[A-Za-z0-9_.:-]+\]?:\d+", address):
        raise ParameterError(
            f"`--scheduler`: expected an address like tcp://HOST:PORT, got {address!r}")
    try:
        from distributed import Client
    except ImportError:
        raise ParameterError(
            "`--scheduler`: the Dask cluster needs dask.distributed, which is not installed; "
            "install it with: pip install 'suspension_ctrl[distributed]'") from None

    def unanswered(exc: BaseException) -> ParameterError:
        if isinstance(exc, (OSError, TimeoutError)):
            return ParameterError(f"`--scheduler`: no Dask scheduler answered at {address} "
                                  f"within {SCHEDULER_TIMEOUT:g} s")
        return ParameterError(f"`--scheduler`: the server at {address} did not answer as a "
                              f"Dask scheduler ({type(exc).__name__})")

    try:
        _probe_scheduler(address)
        client = Client(address, timeout=SCHEDULER_TIMEOUT, set_as_default=False)
    except Exception as exc:  # refused, timed out, or not a Dask scheduler
        raise unanswered(exc) from None
    try:
        yield client
    finally:
        client.close()


def _probe_scheduler(address: str) -> None:
    """Connect to a Dask scheduler and hang up; raises if nothing answers as one in time."""
    import asyncio
    import logging

    from distributed.comm import connect

    async def probe() -> None:
        comm = await connect(address, timeout=SCHEDULER_TIMEOUT)
        await comm.close()

    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    asyncio.run(asyncio.wait_for(probe(), SCHEDULER_TIMEOUT + 1.0))


def _tyre_option(parser: argparse.ArgumentParser, what: str) -> None:
    """``--tyre point|disc:RADIUS|patch:LENGTH`` (see :func:`_tyre_road`)."""
    parser.add_argument("--tyre", default=None, metavar="point|disc:RADIUS|patch:LENGTH",
                        help=f"{what}: point contact (default), a rigid disc of radius "
                        "RADIUS or the mean over the contact length LENGTH [m]")


def _build_parser() -> _Parser:
    parser = _Parser(prog=PROG, description="Exact shock response of vehicle suspensions.")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    sp = sub.add_parser("spectrum", help="normalised shock response spectrum")
    sp.add_argument("--model", default="sdof", choices=["sdof", "quarter-car"],
                    help="suspension model")
    sp.add_argument("--mass-ratio", type=float, default=None,
                    help="quarter car: unsprung over sprung mass mu/ms (default 0.1)")
    sp.add_argument("--stiffness-ratio", type=float, default=None,
                    help="quarter car: tyre over suspension stiffness kt/ks (default 10)")
    sp.add_argument("--damper", default="linear",
                    choices=["linear", "jounce-rebound", "switched"],
                    help="damper: linear; jounce-rebound (c_j = alpha c_r, zeta the rebound "
                    "ratio); switched (c_d = alpha c_a on the bump, zeta the ratio after it)")
    sp.add_argument("--ratio", required=True, help="frequency ratios w/wn: a,b,c or start:stop:n")
    sp.add_argument("--zeta", required=True, help="damping ratios: a,b,c or start:stop:n")
    sp.add_argument("--alpha", default=None,
                    help="bi-state dampers: ratio of damping coefficients, a,b,c or start:stop:n")
    sp.add_argument(
        "--method",
        default="exact",
        choices=["exact", "short-bump", "long-bump", "rk4-thesis"],
        help="exact closed form (default); short-bump or long-bump laws; or fixed-step "
        "RK4 with step tp/10, peaks read off the samples",
    )
    sp.add_argument("--format", default="table", choices=["json", "table", "csv"],
                    help="output format: table (main columns), csv or json (every key)")
    _parallel_options(sp)

    pk = sub.add_parser("peaks", help="exact peaks of a model over a bump at given speeds")
    pk.add_argument("--model", default=None, metavar="MODEL.json",
                    help="the model (SI): sdof, quarter-car, half-car or state-space, its "
                    "dampers linear or not; every output's peak and its time")
    pk.add_argument("--bump", default=None,
                    help="with --model: versed-sine:LENGTH:HEIGHT or "
                    "trapezoid:LENGTH:HEIGHT[:TOP] [m]")
    pk.add_argument("--mass", type=float, default=None, help="SDOF sprung mass [kg]")
    pk.add_argument("--stiffness", type=float, default=None,
                    help="SDOF spring stiffness [N/m]")
    pk.add_argument("--damping", type=float, default=None,
                    help="SDOF damping coefficient [N s/m]")
    pk.add_argument("--height", type=float, default=None, help="SDOF: bump height [m]")
    pk.add_argument("--length", type=float, default=None, help="SDOF: bump length [m]")
    pk.add_argument("--speed", required=True, help="speeds [m/s]: a,b,c or start:stop:n")
    pk.add_argument("--contact", default="bilateral", choices=["bilateral", "unilateral"],
                    help="with --model: the tyre stays on the road (bilateral, default) or "
                    "pushes but never pulls (unilateral: the wheel can leave the road; rows "
                    "gain lift_off, lift_offs, airborne_time [s], min_contact_force [N])")
    pk.add_argument("--gravity", type=float, default=None,
                    help="with --contact unilateral: g [m/s^2] for the tyres' static loads "
                    "(default 9.81)")
    _tyre_option(pk, "with --model: the road the wheel follows")
    pk.add_argument("--format", default="table", choices=["json", "table", "csv"],
                    help="output format: table, csv or json")
    _parallel_options(pk)

    ct = sub.add_parser("control", help="exact peaks of a model whose dampers follow a "
                        "semi-active control law, over a bump at given speeds")
    ct.add_argument("--law", required=True, choices=list(CONTROL_LAWS),
                    help="on-off law: skyhook (c_max when x' z' > 0), groundhook (c_max when "
                    "-xu' z' > 0) or hybrid (--gain G: G c_sky + (1 - G) c_ground)")
    ct.add_argument("--model", required=True, metavar="MODEL.json",
                    help="the vehicle (SI); its dampers are replaced by the law, on every axle")
    ct.add_argument("--bump", required=True,
                    help="versed-sine:LENGTH:HEIGHT or trapezoid:LENGTH:HEIGHT[:TOP] [m]")
    ct.add_argument("--speed", required=True, help="speeds [m/s]: a,b,c or start:stop:n")
    ct.add_argument("--damping-min", required=True, type=float, metavar="CMIN",
                    help="least damping coefficient c_min [N s/m]")
    ct.add_argument("--damping-max", required=True, type=float, metavar="CMAX",
                    help="largest damping coefficient c_max [N s/m]")
    ct.add_argument("--gain", type=float, default=None,
                    help="hybrid: the weight of skyhook G in [0, 1] (default 0.5)")
    ct.add_argument("--format", default="json", choices=["json", "table", "csv"],
                    help="output format: json (default), table or csv")
    _parallel_options(ct)

    rr = sub.add_parser("random-road", help="exact r.m.s. responses of a linear model on an "
                        "ISO 8608 random road")
    rr.add_argument("--model", required=True, metavar="MODEL.json",
                    help="the vehicle (linear dampers); every wheel on the first one's track")
    road = rr.add_mutually_exclusive_group(required=True)
    road.add_argument("--class", dest="road_class", metavar="A..H",
                      help="ISO 8608 class (its geometric mean Gd(n0))")
    road.add_argument("--roughness", metavar="GD_N0",
                      help="Gd(n0) [m^3] at n0 = 0.1 cycle/m")
    rr.add_argument("--waviness", default="2", help="w of Gd(n) = Gd(n0) (n/n0)^-w (2)")
    rr.add_argument("--speed", required=True, help="speeds [m/s]: a,b,c or start:stop:n")
    rr.add_argument("--format", default="json", choices=["json", "table", "csv"],
                    help="output format: json (default), table or csv")

    er = sub.add_parser("effective-road", help="the road the wheel centre of a finite tyre "
                        "follows over a bump")
    er.add_argument("--bump", required=True,
                    help="versed-sine:LENGTH:HEIGHT or trapezoid:LENGTH:HEIGHT[:TOP] [m]")
    er.add_argument("--tyre", required=True, metavar="disc:RADIUS|patch:LENGTH|point",
                    help="a rigid disc of radius RADIUS, or the mean over the whole contact "
                    "length LENGTH centred on the wheel centre [m]; point: the bump itself")
    er.add_argument("--position", required=True,
                    help="wheel-centre positions from the bump's start [m] (negative before "
                    "it): a,b,c or start:stop:n")
    er.add_argument("--format", default="table", choices=["json", "table", "csv"],
                    help="output format: table, csv or json")

    fd = sub.add_parser("fit-damper", help="fit a piece-wise linear damper to rig records")
    fd.add_argument("records", nargs="+", metavar="RIG.csv",
                    help="rig records (CSV with a header), one per test frequency")
    fd.add_argument("--regions-per-side", default="auto",
                    help="linear regions on each side of zero velocity (default: chosen by "
                    "BIC among 1-4)")
    fd.add_argument("--columns", default=None,
                    help="column names, e.g. time=t,displacement=x,force=F")
    fd.add_argument("--displacement-unit", default=None, choices=["mm", "m"],
                    help="displacement unit (default: the header's, else mm)")
    fd.add_argument("--force-unit", default=None, choices=["N", "kN"],
                    help="force unit (default: the header's, else N)")
    fd.add_argument("--format", default="json", choices=["json", "table", "csv"],
                    help="output format: json (default), table or csv")

    fr = sub.add_parser("fit-ride", help="peaks, modes and the quarter car that fits ride "
                        "records over a bump")
    fr.add_argument("records", nargs="+", metavar="RECORD.csv",
                    help="ride records (CSV with a header), one per run")
    fr.add_argument("--bump", required=True,
                    help="bump profile [m]: trapezoid:LENGTH:HEIGHT[:TOP] (TOP default "
                    "LENGTH/3) or versed-sine:LENGTH:HEIGHT")
    fr.add_argument("--pulses-per-metre", type=float, default=None,
                    help="calibration of the pulses channel [1/m] (the reference's was 55)")
    fr.add_argument("--speed", default=None,
                    help="speed of each run [m/s] instead of the pulses: one value, or one "
                    "per record (a,b,c)")
    fr.add_argument("--unit", default=None, choices=["m/s^2", "g"],
                    help="acceleration unit (default: the header's, else m/s^2)")
    fr.add_argument("--columns", default=None,
                    help="column names, e.g. time=t,front_body=fb,front_axle=fa,pulses=p")
    fr.add_argument("--model", default="quarter-car", choices=["quarter-car", "sdof"],
                    help="model to fit (default quarter-car)")
    fr.add_argument("--cutoff", type=float, default=50.0,
                    help="zero-phase low-pass cut-off [Hz] (default 50)")
    fr.add_argument("--acquisition-filter", type=float, default=None,
                    help="cut-off [Hz] of the recorder's causal anti-aliasing filter, if "
                    "known (4th-order Butterworth): modelled in the history fit")
    _tyre_option(fr, "the road the model's wheel follows")
    fr.add_argument("--format", default="json", choices=["json", "table", "csv"],
                    help="output format: json (default, every key); table (a row per run "
                    "and axle, then the fit per axle); csv (a row per run and axle)")

    wt = sub.add_parser("weighting", help="ISO 2631-1 / BS 6841 frequency weighting: "
                        "magnitude and phase")
    wt.add_argument("--name", required=True, choices=list(_WEIGHTING_NAMES),
                    help="the weighting: Wk, Wd, Wf, Wc, We, Wj (ISO 2631-1) or Wb (BS 6841)")
    wt.add_argument("--frequency", required=True,
                    help="frequencies [Hz]: a,b,c or start:stop:n")
    wt.add_argument("--format", default="table", choices=["json", "table", "csv"],
                    help="output format: table, csv or json")

    cf = sub.add_parser("comfort", help="ISO 2631-1 comfort metrics of acceleration records")
    cf.add_argument("records", nargs="+", metavar="RECORD.csv",
                    help="records (CSV with a header: time [s] and the channel)")
    cf.add_argument("--channel", required=True, help="the column to assess")
    cf.add_argument("--weighting", default="Wk", choices=[*_WEIGHTING_NAMES, "none"],
                    help="frequency weighting (default Wk); none for unweighted values")
    cf.add_argument("--unit", default=None, choices=["m/s^2", "g"],
                    help="acceleration unit (default: the header's, else m/s^2)")
    cf.add_argument("--columns", default=None,
                    help="column names, e.g. time=t,NAME=az (NAME the --channel)")
    cf.add_argument("--format", default="json", choices=["json", "table", "csv"],
                    help="output format: json (default), table or csv")

    lm = sub.add_parser("limit", help="least peak acceleration any damper force can achieve")
    lm.add_argument("--ratio", type=float, required=True,
                    help="frequency ratio w/wn = tn/tp of the bump")
    lm.add_argument("--rattle", type=float, required=True,
                    help="rattle space: largest |z| allowed, over the bump height hb")
    lm.add_argument("--semi-active", action="store_true",
                    help="the semi-active bound: the SDOF's spring kept, damping ratio "
                         "zeta(t) anywhere in [--zeta-min, --zeta-max]")
    lm.add_argument("--zeta-min", type=float, default=None,
                    help="least damping ratio of the semi-active damper (with --semi-active)")
    lm.add_argument("--zeta-max", type=float, default=None,
                    help="largest damping ratio of the semi-active damper (with --semi-active)")
    lm.add_argument("--format", default="json", choices=["json", "table", "csv"],
                    help="output format: json (default), table or csv")
    return parser


def _spectrum_rows(args: argparse.Namespace, executor: object) -> Rows | list[dict[str, Any]]:
    ratio = parse_list("--ratio", args.ratio)
    zeta = parse_list("--zeta", args.zeta)
    if args.alpha is not None and args.damper == "linear":
        raise ParameterError(
            f"`--alpha`: applies only to bi-state dampers, not to --damper {args.damper}"
        )
    _check("--ratio", ratio, lambda a: a > 0, "> 0")
    _check("--zeta", zeta, lambda a: a >= 0, ">= 0")
    if args.damper != "linear":
        return _bistate_rows(args, ratio, zeta, executor)
    if args.model == "quarter-car":
        if args.method != "exact":
            raise ParameterError(
                f"`--method`: the quarter car has only the exact method, got {args.method}"
            )
        from suspension_ctrl.analysis.quarter_car import quarter_car_spectrum

        m = 0.1 if args.mass_ratio is None else args.mass_ratio
        k = 10.0 if args.stiffness_ratio is None else args.stiffness_ratio
        _check("--mass-ratio", np.array([m]), lambda a: a > 0, "> 0")
        _check("--stiffness-ratio", np.array([k]), lambda a: a > 0, "> 0")
        return quarter_car_spectrum(ratio, zeta, mass_ratio=m, stiffness_ratio=k,
                                    executor=executor).rows()
    for opt in ("--mass-ratio", "--stiffness-ratio"):
        if getattr(args, opt[2:].replace("-", "_")) is not None:
            raise ParameterError(f"`{opt}`: applies only to --model quarter-car")
    from suspension_ctrl import sweep
    from suspension_ctrl.analysis.spectra import (
        MAIN_QUANTITIES,
        sdof_spectrum_sweep,
        spectrum_rows,
    )

    if args.method == "exact":
        points, res = sdof_spectrum_sweep(ratio, zeta, MAIN_QUANTITIES, executor=executor)
    else:
        from suspension_ctrl import validation as v

        v.grid("ratio", ratio, v.positive)
        v.grid("zeta", zeta, v.nonnegative)
        rr, zz = np.meshgrid(ratio, zeta, indexing="ij")
        points = {"ratio": rr.ravel(), "zeta": zz.ravel()}
        if args.method in ("short-bump", "long-bump"):
            from suspension_ctrl.analysis.approximations import approximate_kernel

            res = sweep.run(approximate_kernel, points, seconds_per_point=1e-7,
                            executor=executor, desc=f"{args.method} spectrum",
                            method=args.method)
        else:
            from suspension_ctrl.engine.stepping import RK4_SECONDS_PER_POINT, rk4_thesis_kernel

            res = sweep.run(rk4_thesis_kernel, points, seconds_per_point=RK4_SECONDS_PER_POINT,
                            executor=executor, desc="rk4-thesis spectrum")
    return spectrum_rows(points, _with_status(res), model=args.model, damper=args.damper,
                         method=args.method)


def _with_status(res: Any) -> dict[str, Any]:
    """A sweep's columns with its ``status`` and (where a point failed) ``message``."""
    n = res.ok.size
    cols = {k: res.columns.get(k, np.full(n, np.nan)) for k in res.columns}
    cols["status"] = res.status.astype(object)
    if not res.ok.all():
        cols["message"] = res.message
    return cols


def _bistate_rows(args: argparse.Namespace, ratio: np.ndarray, zeta: np.ndarray,
                  executor: object) -> Rows | list[dict[str, Any]]:
    if args.alpha is None:
        raise ParameterError(f"`--alpha`: required with --damper {args.damper}")
    alpha = parse_list("--alpha", args.alpha)
    _check("--alpha", alpha, lambda a: a >= 0, ">= 0")
    if args.model == "sdof":
        for opt in ("--mass-ratio", "--stiffness-ratio"):
            if getattr(args, opt[2:].replace("-", "_")) is not None:
                raise ParameterError(f"`{opt}`: applies only to --model quarter-car")
    if args.method not in ("exact", "rk4-thesis"):
        raise ParameterError(
            f"`--method`: bi-state dampers have the exact and rk4-thesis methods, "
            f"got {args.method}"
        )
    if args.method == "rk4-thesis":
        if args.model != "sdof":
            raise ParameterError("`--method`: rk4-thesis is for --model sdof only")
        from suspension_ctrl import sweep
        from suspension_ctrl.analysis.spectra import spectrum_rows
        from suspension_ctrl.hybrid.study import BISTATE_RK4_SECONDS_PER_POINT, bistate_rk4_kernel

        rr, zz, aa = (x.ravel() for x in np.meshgrid(ratio, zeta, alpha, indexing="ij"))
        points = {"ratio": rr, "zeta": zz, "alpha": aa}
        res = sweep.run(bistate_rk4_kernel, points,
                        seconds_per_point=BISTATE_RK4_SECONDS_PER_POINT, executor=executor,
                        desc=f"{args.damper} rk4-thesis spectrum", damper=args.damper,
                        names=[f"peak_{q}" for q in ("acceleration", "displacement",
                                                     "relative_displacement")])
        return spectrum_rows(points, _with_status(res), model=args.model, damper=args.damper,
                             method=args.method)
    from suspension_ctrl import hybrid

    kw = {}
    if args.model == "quarter-car":
        kw["mass_ratio"] = 0.1 if args.mass_ratio is None else args.mass_ratio
        kw["stiffness_ratio"] = 10.0 if args.stiffness_ratio is None else args.stiffness_ratio
        _check("--mass-ratio", np.array([kw["mass_ratio"]]), lambda a: a > 0, "> 0")
        _check("--stiffness-ratio", np.array([kw["stiffness_ratio"]]), lambda a: a > 0, "> 0")
    return hybrid.bistate_spectrum(ratio, zeta, alpha, damper=args.damper, model=args.model,
                                   executor=executor, **kw).rows()


def _fit_damper(args: argparse.Namespace) -> dict[str, Any]:
    from suspension_ctrl.measurements.rig import fit_records, parse_columns, read_rig_csv

    n = args.regions_per_side
    if n != "auto":
        if not n.isdigit() or not 1 <= int(n) <= 6:
            raise ParameterError(
                f"`--regions-per-side`: must be an integer in [1, 6] or auto, got {n!r}")
        n = int(n)
    columns = parse_columns(args.columns) if args.columns else None
    records = [read_rig_csv(p, columns=columns, displacement_unit=args.displacement_unit,
                            force_unit=args.force_unit) for p in args.records]
    out = fit_records(records, regions_per_side=n).in_rig_units()
    out["files"] = [str(p) for p in args.records]
    return out


def _fit_ride(args: argparse.Namespace) -> dict[str, Any]:
    from suspension_ctrl.measurements.ride import parse_columns, read_ride_csv
    from suspension_ctrl.measurements.ride_fit import analyse_run, fit_ride
    from suspension_ctrl.roads.profiles import parse_bump

    bump = parse_bump(args.bump)
    if args.tyre is not None:
        from suspension_ctrl.measurements.ride_fit import FIT_ROAD_RTOL

        # the wheel centre's road; its start is where the records' motion starts
        bump, _ = _tyre_road(args.tyre, bump, rtol=FIT_ROAD_RTOL)
    if (args.speed is None) == (args.pulses_per_metre is None):
        raise ParameterError("give either `--pulses-per-metre` (speed from the pulses "
                             "channel) or `--speed`, not both or neither")
    n = len(args.records)
    speeds: list[float | None] = [None] * n
    if args.speed is not None:
        values = parse_list("--speed", args.speed)
        _check("--speed", values, lambda a: a > 0, "> 0")
        if values.size not in (1, n):
            raise ParameterError(f"`--speed`: give one speed or one per record ({n}), got "
                                 f"{values.size}")
        speeds = [float(x) for x in np.broadcast_to(values, (n,))]
    else:
        _check("--pulses-per-metre", np.array([args.pulses_per_metre]), lambda a: a > 0,
               "> 0")
    _check("--cutoff", np.array([args.cutoff]), lambda a: a > 0, "> 0")
    columns = parse_columns(args.columns) if args.columns else None
    runs = []
    for path, speed in zip(args.records, speeds, strict=True):
        rec = read_ride_csv(path, columns=columns, unit=args.unit)
        runs.append(analyse_run(rec, bump, speed=speed,
                                pulses_per_metre=None if speed else args.pulses_per_metre,
                                cutoff_hz=args.cutoff))
    runs = [dataclasses.replace(run, source=str(path))
            for run, path in zip(runs, args.records, strict=True)]
    if args.acquisition_filter is not None:
        _check("--acquisition-filter", np.array([args.acquisition_filter]), lambda a: a > 0,
               "> 0")
    return fit_ride(runs, bump, model=args.model, cutoff_hz=args.cutoff,
                    acquisition_filter_hz=args.acquisition_filter).to_dict()


def _ride_rows(result: dict[str, Any]) -> list[dict[str, Any]]:
    rows = []
    for run in result["runs"]:
        for axle in ("front", "rear"):
            if axle not in run:
                continue
            row = {"file": run["file"], "speed": run["speed"], "axle": axle}
            row.update({k: run[axle][k] for k in (
                "peak_body_acceleration", "peak_axle_acceleration", "body_frequency_hz",
                "body_damping_ratio", "wheel_hop_frequency_hz", "lift_off", "airborne_time")})
            fit = result["fit"].get(axle)
            left_out = {x["file"] for x in (fit or {}).get("excluded_runs", [])}
            row["in_fit"] = fit is not None and run["file"] not in left_out
            rows.append(row)
    return rows


def _ride_fit_rows(result: dict[str, Any]) -> list[dict[str, Any]]:
    """The fitted parameters, one row per axle, for the table format."""
    keys = ("body_frequency_hz", "damping_ratio", "wheel_hop_frequency_hz", "mass_ratio")
    rows = []
    for axle, fit in result["fit"].items():
        row: dict[str, Any] = {"axle": axle, "model": fit["model"]}
        for k in keys:
            if k in fit:
                row[k] = fit[k]
                row[k + "_stderr"] = fit.get(k + "_stderr")
        rows.append(row)
    return rows


def _limit_rows(args: argparse.Namespace) -> dict[str, Any]:
    from suspension_ctrl.analysis.limit import normalised_limit

    _check("--ratio", np.array([args.ratio]), lambda a: a > 0, "> 0")
    _check("--rattle", np.array([args.rattle]), lambda a: a > 0, "> 0")
    if args.semi_active:
        return _semi_active_row(args)
    for opt, val in (("--zeta-min", args.zeta_min), ("--zeta-max", args.zeta_max)):
        if val is not None:
            raise ParameterError(f"`{opt}`: only with --semi-active, got {val:g}")
    value = normalised_limit(args.ratio, args.rattle)
    value = getattr(value, "min_peak_acceleration", value)
    return {"ratio": float(args.ratio), "rattle": float(args.rattle),
            "min_peak_acceleration": float(value)}


def _semi_active_row(args: argparse.Namespace) -> dict[str, Any]:
    """``limit --semi-active``: the bracket of the semi-active SDOF's limit."""
    from suspension_ctrl.analysis.semi_active import semi_active_limit

    for opt, val in (("--zeta-min", args.zeta_min), ("--zeta-max", args.zeta_max)):
        if val is None:
            raise ParameterError(f"`{opt}`: required with --semi-active")
        _check(opt, np.array([val]), lambda a: a >= 0, ">= 0")
    if args.zeta_min > args.zeta_max:
        raise ParameterError(f"`--zeta-min`: must be <= --zeta-max = {args.zeta_max:g}, got "
                             f"{args.zeta_min:g}")
    return semi_active_limit(args.ratio, args.rattle, args.zeta_min, args.zeta_max).to_dict()


def _check(name: str, arr: np.ndarray, ok, rule: str) -> None:
    bad = arr[~(ok(arr) & np.isfinite(arr))]
    if bad.size:
        raise ParameterError(f"`{name}`: must be {rule}, got {bad[0]:g}")


def _model_peaks_rows(args: argparse.Namespace, executor: object) -> Rows:
    """``peaks --model MODEL.json --bump ...``: every output's exact peak and its time."""
    from suspension_ctrl.files import load_model
    from suspension_ctrl.roads.profiles import parse_bump

    given = [f"--{o}" for o in ("mass", "stiffness", "damping", "height", "length")
             if getattr(args, o) is not None]
    if given:
        raise ParameterError(f"`{given[0]}`: not with --model (the model file holds the "
                             "vehicle, --bump the bump)")
    if args.bump is None:
        raise ParameterError("`--bump`: required with --model, e.g. versed-sine:0.5:0.05 or "
                             "trapezoid:0.45:0.06")
    bump = parse_bump(args.bump)
    speeds = parse_list("--speed", args.speed)
    _check("--speed", speeds, lambda a: a > 0, "> 0")
    unilateral = args.contact == "unilateral"
    gravity = _gravity(args)
    road, offset = _tyre_road(args.tyre, bump)
    loaded = load_model(args.model)
    model = loaded.model
    if unilateral and not model.tyres:
        raise ParameterError(
            f"`--contact unilateral`: the model in {args.model} ({model.name}) has no tyre; "
            "unilateral contact needs a quarter car or a half car")
    if loaded.linear and not unilateral:
        from suspension_ctrl.engine.response import peaks_sweep

        speeds, res = peaks_sweep(model, road, speeds, executor=executor)
    else:
        from suspension_ctrl.hybrid.study import bump_peaks_sweep

        speeds, res = bump_peaks_sweep(model, loaded.dampers, road, speeds,
                                       outputs=model.outputs, contact=args.contact,
                                       gravity=gravity, executor=executor)
    cols = _with_status(res)
    out: dict[str, Any] = {"speed": speeds}
    for o in model.outputs:
        out[f"peak_{o}"] = cols[f"peak_{o}"]
        # the effective road starts `offset` (<= 0) from the bump's start: times from
        # the wheel centre reaching the bump's start
        out[f"peak_time_{o}"] = (cols[f"peak_time_{o}"] if offset == 0.0
                                 else cols[f"peak_time_{o}"] + offset / speeds)
    if unilateral:
        flights = cols["lift_offs"]
        ok = res.ok
        out["lift_off"] = np.array([bool(k > 0) if good else None
                                    for k, good in zip(flights, ok, strict=True)], dtype=object)
        out["lift_offs"] = np.array([int(k) if good else None
                                     for k, good in zip(flights, ok, strict=True)], dtype=object)
        out["airborne_time"] = cols["airborne_time"]
        out["min_contact_force"] = cols["min_contact_force"]
    out["status"] = cols["status"]
    if "message" in cols:
        out["message"] = cols["message"]
    return _status_rows(out, speeds.size)


#: Control laws of ``control --law``.
CONTROL_LAWS = ("skyhook", "groundhook", "hybrid")


def _control_rows(args: argparse.Namespace, executor: object) -> Rows:
    """``control``: the exact peaks of the model with its dampers under the law, per speed,
    with ``law``, ``switches``, ``switches_on_bump`` and ``sliding``."""
    from suspension_ctrl.files import load_model
    from suspension_ctrl.hybrid.control import OnOffLaw
    from suspension_ctrl.hybrid.study import control_peaks_sweep
    from suspension_ctrl.roads.profiles import parse_bump

    bump = parse_bump(args.bump)
    speeds = parse_list("--speed", args.speed)
    _check("--speed", speeds, lambda a: a > 0, "> 0")
    lo, hi = args.damping_min, args.damping_max
    for opt, val in (("--damping-min", lo), ("--damping-max", hi)):
        if not (np.isfinite(val) and val >= 0):
            raise ParameterError(f"`{opt}`: must be >= 0 N s/m, got {val:g}")
    if lo > hi:
        raise ParameterError(f"`--damping-min`: {lo:g} is above --damping-max {hi:g} N s/m")
    if args.gain is not None and args.law != "hybrid":
        raise ParameterError(f"`--gain`: applies to --law hybrid, not {args.law}")
    gain = 0.5 if args.gain is None else args.gain
    if not 0.0 <= gain <= 1.0:
        raise ParameterError(f"`--gain`: must be in [0, 1], got {gain:g}")
    model = load_model(args.model).model
    if not model.dampers:
        raise ParameterError(f"`--model`: {args.model} ({model.name}) declares no damper for "
                             "the law to control")
    if args.law != "skyhook" and not model.tyres:
        raise ParameterError(f"`--law`: {args.law} measures the wheel, and {args.model} "
                             f"({model.name}) has none (not defined on the SDOF)")
    law = OnOffLaw(args.law, lo, hi, gain)
    dampers = {p.name: law for p in model.dampers}
    speeds, res = control_peaks_sweep(model, dampers, bump, speeds, executor=executor)
    cols = _with_status(res)
    out: dict[str, Any] = {"speed": speeds}
    for o in model.outputs:
        out[f"peak_{o}"] = cols[f"peak_{o}"]
        out[f"peak_time_{o}"] = cols[f"peak_time_{o}"]
    out["law"] = args.law
    ok = res.ok
    for key in ("switches", "switches_on_bump"):
        out[key] = np.array([int(k) if good else None for k, good in
                             zip(cols.get(key, np.zeros(ok.size)), ok, strict=True)],
                            dtype=object)
    out["sliding"] = np.array([bool(k) if good else None for k, good in
                               zip(cols.get("sliding", np.zeros(ok.size)), ok, strict=True)],
                              dtype=object)
    out["status"] = cols["status"]
    if "message" in cols:
        out["message"] = cols["message"]
    return _status_rows(out, speeds.size)


def _gravity(args: argparse.Namespace) -> float:
    """``--gravity`` [m/s^2] (only with ``--contact unilateral``), default 9.81."""
    if args.gravity is None:
        return 9.81
    if args.contact != "unilateral":
        raise ParameterError("`--gravity`: only with --contact unilateral (the static loads "
                             "of a tyre that can leave the road)")
    g = args.gravity
    if not (np.isfinite(g) and g > 0):
        raise ParameterError(f"`--gravity`: must be > 0 m/s^2, got {g:g}")
    return float(g)


def _tyre_road(text: str | None, bump: object,
               rtol: float | None = None) -> tuple[object, float]:
    """``--tyre``: the road the engines solve and where it starts from the bump's start [m]
    (the effective road sampled to ``rtol`` of the bump's height, by default the
    envelope module's)."""
    from suspension_ctrl.roads.envelope import effective_road, parse_tyre

    tyre = parse_tyre("point" if text is None else text)
    if tyre.kind == "point":
        return bump, 0.0
    eff = (effective_road(bump, tyre) if rtol is None
           else effective_road(bump, tyre, rtol=rtol))
    return eff.profile, eff.offset


def _random_road_rows(args: argparse.Namespace) -> Rows:
    """``random-road``: each output's exact r.m.s. at each speed on an ISO 8608 road; the
    outputs of infinite variance are named on stderr with the reason."""
    from suspension_ctrl.analysis.random_response import road_rms
    from suspension_ctrl.comfort.random_road import weighted_road_rms
    from suspension_ctrl.files import load_model
    from suspension_ctrl.roads.random import class_roughness, road_class

    speeds = parse_list("--speed", args.speed)
    _check("--speed", speeds, lambda a: a > 0, "> 0 m/s")
    if speeds.size > MAX_POINTS:
        raise ParameterError(f"`--speed`: at most {MAX_POINTS} speeds, got {speeds.size}")
    if args.road_class is not None:
        gd = class_roughness(args.road_class)
        name = args.road_class.strip().upper()
    else:
        gd = _positive_number("--roughness", args.roughness, "m^3")
        name = road_class(gd)
    waviness = _positive_number("--waviness", args.waviness, "")
    loaded = load_model(args.model)
    if not loaded.linear:
        raise ParameterError(f"`--model`: {args.model} has a nonlinear damper; random-road "
                             "solves linear models")
    model = loaded.model
    results = [road_rms(model, float(x), gd, waviness) for x in speeds]
    columns: dict[str, object] = {"speed": speeds, "class": name, "roughness": gd,
                                  "waviness": waviness}
    for out in model.outputs:
        if out in results[0].rms:
            columns[f"rms_{out}"] = np.array([r.rms[out] for r in results])
    for out, why in results[0].infinite.items():
        print(f"{PROG}: rms_{out} left out: {why}", file=sys.stderr)
    if "body_acceleration" in results[0].rms:
        columns["weighted_rms_body_acceleration"] = np.array(
            [weighted_road_rms(model, float(x), gd, waviness=waviness) for x in speeds])
    else:
        print(f"{PROG}: weighted_rms_body_acceleration left out: the model has no "
              "body_acceleration of finite variance", file=sys.stderr)
    return Rows(columns, speeds.size)


def _positive_number(option: str, text: str, unit: str) -> float:
    """``text`` as a finite number > 0, or a ParameterError naming ``option``."""
    try:
        value = float(text)
    except ValueError:
        raise ParameterError(f"`{option}`: not a number: {text!r}") from None
    if not (np.isfinite(value) and value > 0):
        raise ParameterError(f"`{option}`: must be > 0{' ' + unit if unit else ''}, got "
                             f"{text}")
    return value


def _effective_road_rows(args: argparse.Namespace) -> Rows:
    """``effective-road``: the effective road's height at each wheel-centre position."""
    from suspension_ctrl.roads.envelope import effective_height, parse_tyre
    from suspension_ctrl.roads.profiles import parse_bump

    bump = parse_bump(args.bump)
    tyre = parse_tyre(args.tyre)
    position = parse_list("--position", args.position)
    _check("--position", position, lambda a: np.isfinite(a), "finite")
    if position.size > MAX_POINTS:
        raise ParameterError(f"`--position`: at most {MAX_POINTS} positions, got "
                             f"{position.size}")
    height = effective_height(bump, tyre, position)
    return Rows({"position": position, "height": np.atleast_1d(height)}, position.size)


def _weighting_rows(args: argparse.Namespace) -> Rows:
    """``weighting``: magnitude and phase [degrees, (-180, 180]] at each frequency [Hz]."""
    from suspension_ctrl.comfort.weighting import weighting_response

    freq = parse_list("--frequency", args.frequency)
    _check("--frequency", freq, lambda a: a >= 0, ">= 0 Hz")
    if freq.size > MAX_POINTS:
        raise ParameterError(f"`--frequency`: at most {MAX_POINTS} frequencies, got "
                             f"{freq.size}")
    h = weighting_response(args.name, freq)
    phase = np.degrees(np.angle(h))
    phase = np.where(phase <= -180.0, phase + 360.0, phase)
    return Rows({"frequency": freq, "magnitude": np.abs(h), "phase": phase}, freq.size)


def _comfort_rows(args: argparse.Namespace) -> Rows:
    """``comfort``: the ISO 2631-1 metrics of one channel of each record."""
    from suspension_ctrl.comfort.metrics import comfort_metrics
    from suspension_ctrl.comfort.weighting import apply_weighting
    from suspension_ctrl.measurements.ride import read_channel_csv
    from suspension_ctrl.measurements.table import parse_columns

    channel = args.channel.strip()
    if not channel or channel == "time":
        raise ParameterError(f"`--channel`: must name a column other than time, got "
                             f"{args.channel!r}")
    columns = parse_columns(args.columns, ("time", channel)) if args.columns else None
    keys = ("file", "channel", "weighting", "duration", "a_w", "vdv", "mtvv",
            "crest_factor", "comfort")
    rows: dict[str, list[Any]] = {k: [] for k in keys}
    for path in args.records:
        _, values, dt = read_channel_csv(path, channel, columns=columns, unit=args.unit)
        try:
            if args.weighting != "none":
                values = apply_weighting(values, dt, args.weighting)
            m = comfort_metrics(values, dt)
        except ParameterError as exc:
            why = str(exc).removeprefix("`signal`: ")
            raise ParameterError(f"{os.path.basename(str(path))}: {why}") from None
        for k, val in zip(keys, (str(path), channel, args.weighting, m.duration, m.a_w,
                                 m.vdv, m.mtvv, m.crest_factor, m.comfort), strict=True):
            rows[k].append(val)
    n = len(args.records)
    cols = {k: np.array(v, dtype=object if k in ("file", "channel", "weighting", "comfort")
                        else float) for k, v in rows.items()}
    return Rows(cols, n)


def _status_rows(columns: dict[str, Any], n: int) -> Rows:
    if "message" in columns:
        columns["message"] = np.array([m or None for m in columns["message"]], dtype=object)
    return Rows(columns, n, optional=("message",))


def _peaks_rows(args: argparse.Namespace, executor: object) -> Rows:
    from suspension_ctrl.analysis.spectra import sdof_speed_sweep
    from suspension_ctrl.models.sdof import SDOF
    from suspension_ctrl.roads.profiles import VersedSineBump

    if args.model is not None:
        return _model_peaks_rows(args, executor)
    missing = [f"--{o}" for o in ("mass", "stiffness", "damping", "height", "length")
               if getattr(args, o) is None]
    if missing:
        raise ParameterError(f"`{missing[0]}`: required (or give --model MODEL.json and "
                             "--bump)")
    if args.bump is not None:
        raise ParameterError("`--bump`: only with --model (the SDOF form takes --height and "
                             "--length)")
    if args.contact != "bilateral" or args.gravity is not None:
        raise ParameterError("`--contact`: the SDOF has no tyre; give --model MODEL.json of a "
                             "quarter car or a half car for unilateral contact")
    if args.tyre is not None:
        from suspension_ctrl.roads.envelope import parse_tyre

        if parse_tyre(args.tyre).kind != "point":
            raise ParameterError(f"`--tyre` {args.tyre!r}: only with --model (the SDOF form "
                                 "is for point contact; give the SDOF as a model file, "
                                 '{"type": "sdof", ...})')
    for opt in ("mass", "stiffness", "height", "length"):
        _check(f"--{opt}", np.array([getattr(args, opt)]), lambda a: a > 0, "> 0")
    _check("--damping", np.array([args.damping]), lambda a: a >= 0, ">= 0")
    system = SDOF.from_physical(args.mass, args.stiffness, args.damping)
    bump = VersedSineBump(height=args.height, length=args.length)
    speeds = parse_list("--speed", args.speed)
    _check("--speed", speeds, lambda a: a > 0, "> 0")
    from suspension_ctrl import validation as v

    speeds = v.grid("speed", speeds, v.positive)
    ratio, cols = sdof_speed_sweep(system, bump, speeds, executor=executor)
    out: dict[str, Any] = {"speed": speeds, "ratio": ratio, "zeta": system.zeta,
                           "natural_frequency_hz": system.fn}
    for q in ("acceleration", "displacement", "relative_displacement", "relative_velocity"):
        out[f"peak_{q}"] = cols[f"peak_{q}"]
        out[f"peak_time_{q}"] = cols[f"peak_time_{q}"]
    out["status"] = "ok"
    return Rows(out, speeds.size)


#: Keys the table format leaves out (the json and csv formats have every key).
_TABLE_SKIP = ("primary_", "residual_", "peak_time_")


def _format(rows: list[dict[str, Any]], fmt: str) -> str:
    if fmt == "json":
        return json.dumps(rows, indent=2, allow_nan=False)
    keys = list(rows[0]) if rows else []
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.DictWriter(buf, fieldnames=keys, lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if v is None else v for k, v in row.items()})
        return buf.getvalue().rstrip("\n")
    # table: the main columns only, aligned
    main = [k for k in keys if not k.startswith(_TABLE_SKIP)]
    cells = [[_cell(row[k]) for k in main] for row in rows]
    widths = [max(len(k), *(len(c[i]) for c in cells)) for i, k in enumerate(main)]
    lines = ["  ".join(k.rjust(w) for k, w in zip(main, widths, strict=True))]
    lines += ["  ".join(c.rjust(w) for c, w in zip(cr, widths, strict=True)) for cr in cells]
    return "\n".join(lines)


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status.

    0 when every point was solved, 1 when some failed (they are in the output, with
    ``"status": "failed"`` and their ``"message"``), 2 for bad input.
    """
    parser = _build_parser()
    failed = False
    try:
        args = parser.parse_args(argv)
        if args.command == "effective-road":
            text = _effective_road_rows(args).format(args.format)
        elif args.command == "weighting":
            text = _weighting_rows(args).format(args.format)
        elif args.command == "random-road":
            text = _random_road_rows(args).format(args.format)
        elif args.command == "comfort":
            text = _comfort_rows(args).format(args.format)
        elif args.command in ("spectrum", "peaks", "control"):
            with _executor(args) as executor:
                if args.command == "spectrum":
                    rows = _spectrum_rows(args, executor)
                elif args.command == "control":
                    rows = _control_rows(args, executor)
                else:
                    rows = _peaks_rows(args, executor)
            if isinstance(rows, Rows):
                status = rows.columns.get("status")
                failed = isinstance(status, np.ndarray) and bool(np.any(status != "ok"))
                text = rows.format(args.format, _TABLE_SKIP)
            else:
                text = _format(rows, args.format)
        else:
            if args.command == "limit":
                row = _limit_rows(args)
                rows = [row]
            elif args.command == "fit-damper":
                row = _fit_damper(args)
                rows = [{k: " ".join(f"{x:g}" if isinstance(x, float) else str(x)
                                     for x in val)
                         if isinstance(val, list) else val
                         for k, val in row.items() if not isinstance(val, dict)}]
            else:
                row = _fit_ride(args)
                rows = _ride_rows(row)
                failed = bool(row.get("unfitted"))
            if args.format == "json":
                text = json.dumps(row, indent=2, allow_nan=False)
            else:
                text = _format(rows, args.format)
                if args.command == "fit-ride" and args.format == "table":
                    text += "\n\n" + _format(_ride_fit_rows(row), "table")
                    for axle, why in row.get("unfitted", {}).items():
                        text += f"\n{axle}: not fitted: {why}"
    except (_UsageError, ParameterError, SimulationError, ArithmeticError) as exc:
        msg = str(exc).replace("\n", " ")
        print(f"{PROG}: error: {msg}", file=sys.stderr)
        return 2
    try:
        print(text)
        sys.stdout.flush()
    except BrokenPipeError:  # e.g. piped into `head`: the reader has what it wanted
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    return 1 if failed else 0
