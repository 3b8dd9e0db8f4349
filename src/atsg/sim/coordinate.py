"""Free motions and straight segments, timed and coordinated with the other arms over the same time.

A free motion is planned by a planner of :data:`~atsg.sim.motion.PLANNERS` against the other arm where it
stands; every timed motion is then checked against the other arm's trajectory over the same time, and a
conflict is resolved by waiting (0.2 s at a time), by planning again against all the poses the other arm
takes meanwhile, by sending an idle other arm out of the way (home, or where it leaves the path free), or,
after wider searches fail, by way of the home pose.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Sequence

import numpy as np

from .cellstate import DT, CellState, UnreachableError
from .motion import direct, search_box, solve, timed
from .robot import Array
from .world import Contact

CART_SPEED = 0.25  # m/s for straight segments (accelerating at 8x that per second)
WAIT = 0.2
WAITS = 25
PLAN_TIME = 0.5  # seconds a free motion may search at its first try (TRY_TIME times that at the next)
TRY_TIME = (1, 4, 10)  # RRT-Connect stops on time, so a loaded machine needs the longer tries
RESOLUTION = 0.04  # radians between the checks along a planned edge (halved when the timed path collides)
MARGINS = (1.6, 3.2, 2 * math.pi)  # radians round start and goal searched, by try
PARK_TURNS = (0, 30, -30, 60, -60, 90, -90, 120, -120, 150, -150, 180)  # degrees about the base from home
PARK_LEANS = (0, 30, -30, 60, -60)  # degrees the upper arm of a parked arm leans from home
SEARCHES = 3  # times the widest search (with the other arm, by way of home, alone) may fail before giving up


class Coordinated(CellState):
    """The cell's state with the motions that extend it: planned, timed, checked against the other arms."""

    def _free(self, arm: str, t0: float, goal: Array, what: str, touching: set[str]) -> float:
        """Plan, time and record a free motion to ``goal`` from ``t0``; return its end (:meth:`_free_to`)."""
        return self._free_to(arm, t0, iter((goal,)), what, touching)[0]

    def _free_to(self, arm: str, t0: float, goals: Iterator[Array], what: str,
                 touching: set[str]) -> tuple[float, int]:
        """Plan, time and record a free motion from ``t0`` to the first of ``goals`` (joint vectors for one
        pose of the tool: its IK branches, the preferred first) that a search reaches; return its end and
        the index of the goal reached.

        A search that fails tries the next goal at the same effort before it searches wider for the first
        again: a branch can be free but shut in (reached only through a collision: the upper arm down
        among the trays), where another branch of the same pose is an easy motion away, and no wider
        search gets into it. ``goals`` is drawn lazily: the others are worked out only when needed.
        While the other arm stands in the way of the start or the goal, or its trajectory crosses the
        timed path, the arm waits (0.2 s at a time; an idle other arm is sent out of the way,
        :meth:`_park_idle`); a goal still in the way of an idle arm once it had that chance gives way to
        the first goal that is not. A crossing also makes the next try plan against every pose the other
        arm takes during the motion (a re-plan), and so does the first search when the straight joint
        segment tried before it crossed the other arm.
        """
        a = self.arms[arm]
        start = a.q
        known = [next(goals)]
        gi, goal = 0, known[0]

        def another() -> bool:  # move on to the next goal; False (back to the first) when none is left
            nonlocal gi, goal
            if gi + 1 == len(known):
                nxt = next(goals, None)
                if nxt is not None:
                    known.append(nxt)
            gi = gi + 1 if gi + 1 < len(known) else 0
            goal = known[gi]
            return gi > 0

        def unblocked() -> None:  # the goal in an idle arm's way: the first goal that is not, if any
            nonlocal gi, goal
            if self._clear(arm, t0, goal, touching) or any(o.busy > t0 + 1e-9 for o in self.arms.values()
                                                           if o.name != arm):
                return  # free, or in the way of an arm that moves on: wait for it
            known.extend(goals)  # the rest of them, a handful of branches
            k = next((k for k, g in enumerate(known) if self._clear(arm, t0, g, touching)), None)
            if k is not None:
                gi, goal = k, known[k]

        waited, retries, fails, t_plan, resolution, lost = 0.0, 0, 0, 0.0, RESOLUTION, 0
        line = self.line_first  # the straight joint segment first, until one crosses the other arm's path
        for _ in range(WAITS * 6):
            window = 0.0
            if waited > 0:  # the idle arm had its chance to park out of the way, and it is still in the way
                unblocked()
            while self._clear(arm, t0, goal, touching) and self._clear(arm, t0, start, touching):
                use_line = line and window == 0 and fails == 0
                planned, took = self._plan(arm, t0, start, goal, touching, window, MARGINS[min(fails, 2)],
                                           resolution, line=use_line)
                t_plan += took
                if planned is None and window > 0:
                    break  # no way round the other arm's sweep: wait instead
                if planned is None:
                    retries += 1
                    if another():
                        continue  # the next branch, searched as hard
                    fails += 1
                    if fails == len(MARGINS):  # last resort: by way of the home pose, two easier motions
                        planned, took = self._via_home(arm, t0, start, goal, touching, resolution)
                        t_plan += took
                        if planned is not None:
                            samples = timed(planned, self.vmax, self.amax, False, dt=DT)
                            if self._conflict(arm, t0, samples, touching) is None:
                                self.motions.append({"arm": arm, "what": what, "planner": self.planner_name,
                                                     "planning_time": round(t_plan, 4), "retries": retries,
                                                     "waited": round(waited, 3), "via": "home"})
                                return self._append(arm, t0, samples), gi
                    if fails >= len(MARGINS):
                        alone = None
                        for k, g in enumerate(known):  # a goal some way reaches, the other arm left out
                            alone, took = self._plan(arm, t0, start, g, touching, 0.0, MARGINS[-1], resolution, True)
                            t_plan += took
                            if alone is not None:
                                gi, goal = k, g
                                break
                        if alone is None:
                            lost += 1
                            if lost == SEARCHES:
                                raise UnreachableError(f"arm {arm}: no collision-free path found for {what}")
                            fails = len(MARGINS) - 1  # a search's failure is no proof: search the widest again
                            continue
                        fails = 1  # a way exists without the other arm: wait for it to move on
                        break
                    continue
                samples = timed(planned, self.vmax, self.amax, False, dt=DT)
                hit = self._conflict(arm, t0, samples, touching)
                if hit is None:
                    self.motions.append({"arm": arm, "what": what, "planner": self.planner_name,
                                         "planning_time": round(t_plan, 4), "retries": retries,
                                         "waited": round(waited, 3)})
                    return self._append(arm, t0, samples), gi
                if use_line:  # crossed something between its checks: the planner now (not a retry: no search failed)
                    line = False
                    if not self._static(arm, hit):  # the other arm's sweep: plan round all it takes meanwhile
                        window = samples[-1][0]
                    continue
                retries += 1
                still = all(o.times[-1] <= t0 + 1e-9 for o in self.arms.values() if o.name != arm)
                if self._parking or still or self._static(arm, hit):  # missed between checks: check finer
                    resolution /= 2
                    if resolution >= RESOLUTION / 8:
                        continue
                    self._static_conflict(arm, what, t0, hit)
                    resolution = RESOLUTION
                    break  # the other arm it keeps meeting stands still: wait for its next motion
                if window > 0:
                    break  # re-planned round the other arm and still crossing it: wait
                window = samples[-1][0]  # re-plan against the other arm's poses over the motion's time
            self._park_idle(arm, t0, (start, goal), frozenset(touching))
            t0 += WAIT
            waited += WAIT
            self._hold(arm, t0)
        raise UnreachableError(f"arm {arm}: {what}: the other arm stays in the way "
                               f"({self._why(arm, t0, goal, touching)})")

    def _via_home(self, arm: str, t0: float, start: Array, goal: Array, touching: set[str],
                  resolution: float) -> tuple[list[Array] | None, float]:
        """Return a free path from ``start`` to the arm's home pose and on to ``goal`` (two plans), or None."""
        home = np.array(self.prep.scene.arm(arm).home)
        first, took1 = self._plan(arm, t0, start, home, touching, 0.0, MARGINS[1], resolution)
        if first is None:
            return None, took1
        second, took2 = self._plan(arm, t0, home, goal, touching, 0.0, MARGINS[1], resolution)
        return (None if second is None else first + second[1:]), took1 + took2

    def _static(self, arm: str, hit: tuple[float, list[Contact]]) -> bool:
        """Whether a conflict involves no other arm (waiting would not resolve it)."""
        return not any(c.a.split("/")[1:2] == [o] or c.b.split("/")[1:2] == [o] for c in hit[1]
                       for o in self.arms if o != arm)

    def _static_conflict(self, arm: str, what: str, t0: float, hit: tuple[float, list[Contact]]) -> None:
        """Raise when a conflict involves no other arm: waiting would not resolve it."""
        if self._static(arm, hit):
            c = hit[1][0]
            raise UnreachableError(f"arm {arm}: {what}: {c.a} would collide with {c.b} ({c.depth * 1000:.1f} mm) "
                                   f"at {t0 + hit[0]:.2f} s")

    def _park_idle(self, arm: str, t: float, keep: Sequence[Array] = (),
                   touching: frozenset[str] = frozenset()) -> None:
        """Send every other arm that stands idle at ``t`` (its last motion done, holding nothing) to where it
        leaves ``arm`` free at each of the joints ``keep`` (what it waits to go through), so that it can
        pass: the re-planning half of conflict resolution. That is its home pose where home leaves them
        free (or nothing is to be kept), else the nearest pose of :meth:`_park_poses` that does (an arm at
        home can still be in the way: the tall rack's tray beside the right arm, which the left arm
        reaches into past the right upper arm); an arm already there stays."""
        if self._parking:
            return
        for name, other in self.arms.items():
            if name == arm or other.busy > t + 1e-9 or other.held:
                continue
            spot = self._park_spot(arm, name, t, keep, touching)
            if float(np.abs(other.q - spot).max()) < 1e-3:
                continue
            saved = (list(other.times), list(other.qs), other.q, other.busy, len(self.motions))
            while other.times[-1] > t:  # it only stands there until its next primitive: go home instead
                other.times.pop()
                other.qs.pop()
            self._hold(name, t)
            self._parking = True  # the arm it makes way for stands still: nothing to wait for
            try:
                other.t = max(other.t, self._free(name, t, spot, "park (out of the other arm's way)", set()))
                self.parks += 1
            except UnreachableError:  # no way there: it stays, and the other arm waits on
                other.times, other.qs, other.q, other.busy = saved[0], saved[1], saved[2], saved[3]
                del self.motions[saved[4]:]
            finally:
                self._parking = False
            self._hold(name, other.t)

    def _park_spot(self, arm: str, name: str, t: float, keep: Sequence[Array], touching: frozenset[str]) -> Array:
        """Return where the idle arm ``name`` parks for ``arm``: the first of :meth:`_park_poses` that is
        free itself and leaves ``arm`` free at every joint vector of ``keep``; home if none does."""
        home = np.array(self.prep.scene.arm(name).home)
        if not keep:
            return home
        for spot in self._park_poses(name):
            if not self._clear(name, t, spot, set()):
                continue
            check = self._checker(arm, t, set(touching), {name: spot})
            if not any(check(q) for q in keep):
                return spot
        return home

    def _park_poses(self, name: str) -> list[Array]:
        """Return the poses an idle arm may park in, nearest its home first: home turned about the base
        (:data:`PARK_TURNS`), the upper arm leant either way (:data:`PARK_LEANS`, the forearm kept level)."""
        home = np.array(self.prep.scene.arm(name).home)
        poses = []
        for lean in PARK_LEANS:
            for turn in PARK_TURNS:
                q = home.copy()
                q[0] += math.radians(turn)
                q[1] += math.radians(lean)
                q[2] -= math.radians(lean)
                if np.all(q >= np.array(self.robot.lower)) and np.all(q <= np.array(self.robot.upper)):
                    poses.append(q)
        return sorted(poses, key=lambda q: float(np.abs(q - home).max()))

    def _plan(self, arm: str, t0: float, start: Array, goal: Array, touching: set[str],
              window: float, margin: float = 1.6, resolution: float = 0.04,
              alone: bool = False, line: bool = False) -> tuple[list[Array] | None, float]:
        """Return a planner's path against the other arms as they stand at ``t0`` (and, with ``window``,
        at every quarter second of the ``window`` seconds after it where they leave start and goal free),
        searching ``margin`` radians round start and goal; and the seconds it took.

        With ``line``, the straight joint segment when it is free: where it is, a search would only add
        detours for the simplifier to take out again, at hundreds of validity checks.
        """
        lo, hi = search_box(self.robot, start, goal, margin)
        frozen = [{x.name: x.at(t0 + k * 0.25) for x in self.arms.values() if x.name != arm}
                  for k in range(int(window / 0.25) + 1)]
        checks = [self._checker(arm, t0, touching, f) for f in frozen]
        checks = [c for c in checks if alone or (not c(start) and not c(goal))] or checks[:1]

        def valid(q: Array) -> bool:
            if alone:
                return not self._others_out(arm, checks[0](q))
            return not any(c(q) for c in checks)

        t = time.perf_counter()
        if line and direct(valid, start, goal, resolution):
            return [start, goal], time.perf_counter() - t
        planned = self.planner(valid, start, goal, lo, hi, PLAN_TIME * TRY_TIME[MARGINS.index(margin)], resolution)
        return (None if planned is None else list(planned.path)), time.perf_counter() - t

    def _ik(self, arm: str, target: Array, near: Array, t: float, touching: set[str]) -> Array | None:
        """Return the IK solution nearest ``near`` that is collision-free but for the other arms (which the
        free motion waits for), or None."""
        return next(self._iks(arm, target, near, t, touching), None)

    def _iks(self, arm: str, target: Array, near: Array, t: float, touching: set[str]) -> Iterator[Array]:
        """Yield the IK solutions that are collision-free but for the other arms, nearest ``near`` first."""
        place = self.prep.scene.arm(arm)
        length = self.prep.scene.tools[self.arms[arm].tool]
        for q in solve(self.robot, place.base, length, target, near):
            if self._clear(arm, t, q, touching, alone=True):
                yield q

    def _go(self, arm: str, t0: float, path: list[Array], dense: bool, touching: set[str], what: str) -> float:
        """Time ``path`` from ``t0``, wait while it conflicts with the other arms, record it; return its end."""
        samples = timed(path, self.vmax, self.amax, dense, CART_SPEED if dense else 0.0, 0.004 if dense else 0.0, DT)
        return self._go_timed(arm, t0, samples, touching, what)

    def _go_timed(self, arm: str, t0: float, samples: list[tuple[float, Array]], touching: set[str],
                  what: str) -> float:
        for k in range(3 * WAITS + 1):
            hit = self._conflict(arm, t0, samples, touching)
            if hit is None:
                if k:
                    self.waits.append({"arm": arm, "what": what, "waited": round(k * WAIT, 3)})
                break
            self._static_conflict(arm, what, t0, hit)
            if k == 3 * WAITS:
                raise UnreachableError(f"arm {arm}: {what}: still colliding with the other arm after waiting "
                                       f"{3 * WAITS * WAIT:.0f} s")
            self._park_idle(arm, t0, [q for _, q in samples[::10]] + [samples[-1][1]], frozenset(touching))
            self._hold(arm, t0 + WAIT)
            t0 += WAIT
        return self._append(arm, t0, samples)
