"""The common DC bus with its capacitor and brake chopper, and the rectifier (MODEL.md §5-6)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from core.robot.drive import BusParams


@dataclass(frozen=True)
class BusTrace:
    """The bus over the samples, all (N,).

    Attributes:
        e_c: usable capacitor energy after each sample [J].
        p_rect: power the rectifier feeds into the bus [W].
        p_chop: power burnt in the brake resistor [W].
    """

    e_c: np.ndarray
    p_rect: np.ndarray
    p_chop: np.ndarray


# Samples summed at once while the capacitor is neither empty nor full.
WINDOW = 256


def run_bus(
    p_bus: np.ndarray, dt: float | np.ndarray, bus: BusParams, e_c0: float = 0.0
) -> BusTrace:
    """Run the capacitor recurrence of MODEL.md §5 sample by sample.

    Sample k takes w = p_bus[k] dt from the capacitor, which cannot go below empty
    (the rectifier gives the rest) nor above E_max (the chopper burns the rest):
    e_c[k] = min(max(e_c[k-1] - w, 0), E_max). Between the instants where it runs
    empty or full this is a running sum, done a window at a time with exactly the
    roundings of the sample-by-sample recurrence (each sum subtracts one sample more);
    while it is empty and the motors draw power, and while it is full and they feed
    it, it stays so and each sample is done on its own in one step.

    Args:
        p_bus: (N,) net power the inverters take from the bus [W].
        dt: sample period [s], or (N,) the period of each sample (a chain's segments
            one after another, each at its own period).
        bus: bus parameters.
        e_c0: usable capacitor energy before the first sample [J].
    """
    e_max = bus.E_max
    n = p_bus.shape[0]
    p_rect = np.maximum(p_bus, 0.0)
    p_chop = np.zeros(n)
    e_c = np.zeros(n)
    step = np.broadcast_to(np.asarray(dt, dtype=float), p_bus.shape)
    energy = p_bus * step
    regen = np.flatnonzero(p_bus < 0.0)
    if regen.size == 0 and e_c0 <= 0.0:
        return BusTrace(e_c=e_c, p_rect=p_rect, p_chop=p_chop)
    demand = np.flatnonzero(energy >= 0.0)
    store = min(max(e_c0, 0.0), e_max)
    k = 0
    while k < n:
        if store == 0.0:  # empty: the rectifier serves the demand until regeneration
            i = int(np.searchsorted(regen, k))
            if i == regen.size:
                break
            k = int(regen[i])
        elif store == e_max and energy[k] < 0.0:  # full: the chopper burns what comes
            i = int(np.searchsorted(demand, k))
            stop = int(demand[i]) if i < demand.size else n
            over = e_max - energy[k:stop]
            p_chop[k:stop] = np.where(over > e_max, (over - e_max) / step[k:stop], 0.0)
            e_c[k:stop] = e_max
            k = stop
            continue
        stop = min(n, k + WINDOW)
        w = energy[k:stop]
        level = np.add.accumulate(np.concatenate([[store], -w]))
        after = level[1:]
        events = np.flatnonzero((after <= 0.0) | (after > e_max))
        m = int(events[0]) if events.size else after.size
        e_c[k : k + m] = after[:m]
        p_rect[k : k + m][w[:m] >= 0.0] = 0.0  # the capacitor gave all of it
        if m == after.size:
            store = float(after[-1])
            k = stop
            continue
        j = k + m
        if after[m] > e_max:
            p_chop[j] = (after[m] - e_max) / step[j]
            store = e_max
        else:  # empty within the sample: it gave what it had, the rectifier the rest
            p_rect[j] = (w[m] - level[m]) / step[j]
            store = 0.0
        e_c[j] = store
        k = j + 1
    return BusTrace(e_c=e_c, p_rect=p_rect, p_chop=p_chop)


def bus_voltage(e_c: np.ndarray, bus: BusParams) -> np.ndarray:
    """DC-bus voltage [V] for usable stored energy `e_c` [J]: sqrt(V_nom² + 2 E_c / C)."""
    return np.sqrt(bus.V_nom**2 + 2.0 * e_c / bus.C)


def rectifier_input(p_rect: np.ndarray, bus: BusParams) -> np.ndarray:
    """Power the rectifier draws from the mains [W] to deliver `p_rect` [W] (MODEL.md §6)."""
    i_dc = p_rect / bus.V_nom
    return p_rect + bus.K_rec_cond * i_dc**2 + bus.K_rec_sw * i_dc
