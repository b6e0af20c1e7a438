"""A robot's battery: a store of energy (Wh) with an always-on survival draw (a SimPy process).

Activities (hop, scan, radio, rolling...) draw their energy with :meth:`Battery.draw` when they
finish: ``power * duration``.  The survival load (heaters, clock) is drawn continuously; it is
settled lazily -- before every activity draw and by the :meth:`Battery.survive` process, which
wakes when the survival load alone would empty the battery and every ``log_interval_s`` to book
the survival energy drawn so far (through ``on_survival``).  When the battery cannot supply a
draw, it gives what is left, stops and calls ``on_empty``.  Bookkeeping is exact: capacity drawn
from = level + sum of :attr:`Battery.drawn_wh` - charged.  The energy maths lives in
:mod:`spherex_des.physics.energy`.

The level is a plain float.  It used to be a ``simpy.Container``, but nothing ever waits on the
battery's energy: every get and put fits at once (a draw takes at most the level, a charge at most
the room), so the container only added a SimPy event per draw that nothing listens to.  The level
changes by the same subtractions and additions as the container's.  The survival process waits on
:meth:`Battery._wake`: one SimPy event that fires, one step after them, on the first of its timer and
the next change of the level -- the order of events a ``timer | changed`` condition gives, without
building its value; a change makes an event only when it is the first one the waiting process is told.
"""

from __future__ import annotations

from collections.abc import Callable, Generator
from typing import Any

import simpy

from spherex_des.physics.energy import activity_energy_wh, time_to_empty_s

#: Levels below this count as empty, Wh (absorbs rounding of lazily settled draws).
EMPTY_WH = 1e-9


class Battery:
    """Energy store of one robot.

    Parameters
    ----------
    env : simpy.Environment
        Simulation environment.
    capacity_wh : float
        Capacity (and charge at launch unless ``level_wh`` says otherwise), Wh.
    survival_power_w : float
        Always-on draw, W.
    level_wh : float, optional
        Charge at launch, Wh (default: full).
    rechargeable : bool
        Whether :meth:`charge` may refill it (primary Li-SOCl2 cells may not).
    log_interval_s : float
        How often the survival energy is booked through ``on_survival``, s.
    on_survival : callable, optional
        ``on_survival(energy_wh, level_wh)``: survival energy drawn since the last booking.
    on_empty : callable, optional
        Called once when the battery runs out.
    """

    def __init__(self, env: simpy.Environment, capacity_wh: float, survival_power_w: float = 0.0, *,
                 level_wh: float | None = None, rechargeable: bool = False, log_interval_s: float = 3600.0,
                 on_survival: Callable[[float, float], None] | None = None,
                 on_empty: Callable[[], None] | None = None) -> None:
        level = capacity_wh if level_wh is None else level_wh
        if capacity_wh <= 0.0 or not 0.0 <= level <= capacity_wh:
            raise ValueError("battery level must lie in [0, capacity] and capacity be positive")
        self.env = env
        self._level_wh = float(level)
        self.initial_wh = level
        self.capacity_wh = capacity_wh
        self.survival_power_w = survival_power_w
        self.rechargeable = rechargeable
        self.log_interval_s = log_interval_s
        self.on_survival = on_survival
        self.on_empty = on_empty
        self.drawn_wh: dict[str, float] = {}
        self.charged_wh = 0.0
        #: power an outside supply (a relay base's charger) gives the survival loads, W (the cells draw the rest)
        self.supplied_w = 0.0
        self.running = True
        self.exhausted = False
        self._settled_s = env.now
        self._unbooked_wh = 0.0
        #: the survival process's pending wake and its trigger; whether a change was signalled to it already
        self._wake_event: simpy.Event | None = None
        self._wake_trigger: Callable[[simpy.Event], None] | None = None
        self._signalled = False
        self.proc: simpy.Process | None = None
        if survival_power_w > 0.0:
            self.proc = env.process(self.survive())

    @property
    def level_wh(self) -> float:
        """Energy left, Wh (survival draw settled up to the last event)."""
        return self._level_wh

    def _take(self, activity: str, energy_wh: float) -> float:
        amount = min(self._level_wh, energy_wh)
        if amount > 0.0:
            self._level_wh -= amount
        drawn = self.drawn_wh
        drawn[activity] = drawn.get(activity, 0.0) + amount
        return amount

    def _notify(self) -> None:
        """Tell the survival process the level changed (it recomputes when the battery runs out).

        Only the first change while it waits counts: an event scheduled now whose processing triggers its
        wake (the ``changed`` event of a ``timeout | changed`` condition).  Changes after that, and changes
        while its wake is triggered already, would be events nobody listens to, so none is made.
        """
        wake = self._wake_event
        if wake is not None and not self._signalled and not wake.triggered and self._wake_trigger is not None:
            self._signalled = True
            self.env.timeout(0.0).callbacks.append(self._wake_trigger)

    def settle(self) -> None:
        """Draw the survival energy accrued since the last settlement (empties the battery if short)."""
        if not self.running:
            return
        dt = self.env.now - self._settled_s
        self._settled_s = self.env.now
        draw_w = self.survival_power_w - self.supplied_w
        if dt <= 0.0 or draw_w <= 0.0:
            return
        need = activity_energy_wh(draw_w, dt)
        self._unbooked_wh += self._take("survival", need)
        if self.level_wh <= EMPTY_WH:
            self._empty()

    def draw(self, activity: str, power_w: float, duration_s: float) -> float:
        """Draw ``power_w`` for ``duration_s`` for ``activity``; return the energy supplied, Wh.

        Less than asked is supplied only when the battery runs out; it then stops (``on_empty``).
        A stopped battery supplies nothing.
        """
        self.settle()
        if not self.running:
            return 0.0
        got = self._take(activity, activity_energy_wh(power_w, duration_s))
        if self.level_wh <= EMPTY_WH and (got > 0.0 or power_w * duration_s > 0.0):
            self._empty()
        elif got > 0.0 and self.proc is not None:
            self._notify()
        return got

    def charge(self, energy_wh: float) -> float:
        """Put energy back (rechargeable packs only); return what fitted, Wh."""
        if not self.rechargeable:
            raise ValueError("a primary battery cannot be recharged")
        self.settle()
        room = self.capacity_wh - self.level_wh
        amount = min(room, energy_wh)
        if amount > 0.0 and self.running:
            self._level_wh += amount
            self.charged_wh += amount
            if self.proc is not None:
                self._notify()
            return amount
        return 0.0

    def supply_loads(self, power_w: float) -> None:
        """From now on an outside supply gives the survival loads ``power_w`` (W; 0: none), the cells the rest.

        The cells draw ``max(0, survival_power_w - power_w)`` for survival (a primary pack on a charger stops
        draining; a rechargeable one takes what the supply has over the loads through :meth:`charge`).  The draw
        up to now is settled first.
        """
        self.settle()
        if power_w == self.supplied_w:
            return
        self.supplied_w = power_w
        if self.proc is not None and self.running:
            self._notify()

    def lose_cells(self, fraction: float) -> float:
        """Lose ``fraction`` of the cells: the capacity and the charge they held go; return the energy lost, Wh.

        Cells in parallel share the charge evenly, so the charge drops in proportion to the capacity.
        The lost charge is booked as the ``cell_loss`` activity (the bookkeeping stays exact).
        """
        if not 0.0 < fraction < 1.0:
            raise ValueError("the fraction of cells lost must lie in (0, 1)")
        self.settle()
        if not self.running:
            return 0.0
        self.capacity_wh *= 1.0 - fraction
        lost = self._take("cell_loss", self.level_wh * fraction)
        if self.level_wh <= EMPTY_WH:
            self._empty()
        elif self.proc is not None:
            self._notify()
        return lost

    def book_survival(self) -> float:
        """Settle and hand the unbooked survival energy to ``on_survival``; return it, Wh."""
        self.settle()
        energy, self._unbooked_wh = self._unbooked_wh, 0.0
        if energy > 0.0 and self.on_survival is not None:
            self.on_survival(energy, self.level_wh)
        return energy

    def stop(self) -> None:
        """The robot is gone: book what was drawn and draw nothing more."""
        if not self.running:
            return
        self.book_survival()
        self.running = False
        if self.proc is not None:
            self._notify()

    def _empty(self) -> None:
        energy, self._unbooked_wh = self._unbooked_wh, 0.0
        if energy > 0.0 and self.on_survival is not None:
            self.on_survival(energy, self.level_wh)
        self.running = False
        self.exhausted = True
        if self.on_empty is not None:
            self.on_empty()

    def _wake(self, delay_s: float) -> simpy.Event:
        """An event that fires after ``delay_s`` or at the next change of the level, whichever comes first.

        It is triggered from the callback of the first of the two to be processed, and so processed one
        step after it, as a ``timeout | changed`` condition would be (the same events in the same order).
        """
        env = self.env
        wake = simpy.Event(env)

        def first(_: simpy.Event) -> None:
            if not wake.triggered:
                wake.succeed()

        env.timeout(delay_s).callbacks.append(first)
        self._wake_event, self._wake_trigger, self._signalled = wake, first, False
        return wake

    def survive(self) -> Generator[simpy.Event, Any, None]:
        """The survival power state: book it every ``log_interval_s``; catch the moment it empties the battery."""
        next_book = self.env.now + self.log_interval_s
        while self.running:
            draw_w = max(0.0, self.survival_power_w - self.supplied_w)
            wait = min(next_book - self.env.now, time_to_empty_s(self.level_wh, draw_w))
            yield self._wake(max(wait, 0.0))
            if not self.running:
                return
            if self.env.now >= next_book - 1e-9:
                self.book_survival()
                next_book += self.log_interval_s
            else:
                self.settle()
