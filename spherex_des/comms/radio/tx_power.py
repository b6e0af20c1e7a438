"""Electrical power of a radio against the share of the band it holds, and the energy its airtime costs (pure).

A sender that holds a share ``s`` of the band (:mod:`~spherex_des.comms.radio.scheduler`) sends a message of
``X`` bits over a link of full-band rate ``R`` in the *elapsed* time ``X / (s R)``.  It is not on the air all of
that time: on an OFDMA band of ``U`` resource units a link that holds ``s U >= 1`` units transmits on them
continuously, but when more links than units share the band (``s U < 1``) each link holds one unit for a
fraction ``s U`` of the time and is off the air the rest.  On a channel that is time-shared whole (``per_link``,
a relay splitting its airtime among its links; the optical path of the mirror trail) a share ``s`` is the
fraction of the time on the air, at the whole band: that is ``U = 1``.  So, while on the air,

* the fraction of the elapsed time on the air is ``min(1, s U)`` (:func:`on_air_fraction`),
* the fraction of the band held is ``max(s, 1 / U)`` (:func:`held_band_fraction`),

and their product is ``s``: the *band-seconds* of a transmission (elapsed time times share, the full-band time
its bits need, ``X / R``) do not depend on how the band is shared.

Transmit power (:func:`tx_power_w`) is a fixed part ``P_0`` (transceiver, synthesizer, baseband and the power
amplifier's bias, drawn while on the air whatever the bandwidth) plus a radiated part that scales with the
bandwidth held at constant power spectral density: ``P(b) = P_0 + (P_full - P_0) b`` for a fraction ``b`` of the
band, ``P_full`` the draw over the whole band at the full output power (``comms.tx_power_dbm``).  Constant power
spectral density is what the link model assumes (a link's rate is its share times its full-band rate, so every
unit keeps the SNR of the full band) and what OFDMA uplink power control does: LTE's PUSCH power is
``min(P_CMAX, P_O + 10 log10(M) + alpha PL + Delta_TF + f)`` dBm for ``M`` resource blocks (3GPP TS 36.213,
§5.1.1.1; NR's TS 38.213, §7.1.1, likewise scales with ``10 log10(2^mu M)``), so the power per block is set by
the path loss and the output power grows with the blocks held, up to the maximum.  Constant total output
instead (all of ``P_full`` into fewer units) would raise the SNR per unit and with it the rate, which the link
model does not do.  The draw that is linear in the radiated power, with a fixed part, is the power model of
Auer et al., "How much energy is needed to run a wireless network?", IEEE Wireless Communications 18(5), 2011
(``P_in = P_0 + Delta_p P_out``).

The energy of a transmission (:func:`tx_energy_j`) is therefore ``P_0 T_on + (P_full - P_0) T_band``, with
``T_on`` the time on the air and ``T_band`` its band-seconds; for one message at one share
(:func:`message_tx_energy_j`) ``X / R (P_0 / max(s, 1 / U) + P_full - P_0)``.  The radiated part costs the same
energy per bit however the band is shared; the fixed part grows as the units held shrink, down to one unit,
and no further when the units are time-shared.  A receiver listens while its sender is on the air, at
``radio_rx_power_w`` (its front end and FFT take the whole band whatever units it decodes: assumed).

An optical sender (a robot beaming data up the mirror trail to a base) is on the air at its laser terminal, not
at its radio: it draws ``optical_tx_w`` (the terminal's optical on level over its wall-plug efficiency,
``relays.optical_tx_power_w / relays.optical_tx_efficiency``) for its time on the air, whatever its share of
the trail's one path (``relays.optical_energy: radio`` charges the radio's draws instead, the earlier model).
Its receiver is a base, which draws nothing from a robot's battery.

``tx_energy_model: elapsed`` keeps the earlier model (every second of the elapsed time at ``P_full``, for the
sender, and at the receive power for the receiver), as a named option.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, NamedTuple

__all__ = ["TX_ENERGY_MODELS", "RadioDraw", "RadioPower", "TxEnergyModel", "air_units", "held_band_fraction",
           "message_tx_energy_j", "on_air_fraction", "tx_energy_j", "tx_power_w"]

#: How a sender's (and its receiver's) radio energy is charged: for the time actually on the air, at the power of
#: the bandwidth held (``on_air``), or for all the elapsed time at the full-band power (``elapsed``, the earlier model)
TxEnergyModel = Literal["on_air", "elapsed"]
TX_ENERGY_MODELS: tuple[TxEnergyModel, ...] = ("on_air", "elapsed")


def air_units(channel: str, resource_units: int, optical: bool) -> int:
    """The units a share of the channel is dealt in, for :func:`on_air_fraction`.

    ``resource_units`` on an ``ofdma`` radio band; 1 where a share is a fraction of the time on the whole
    channel (``per_link``, and the optical path of the mirror trail).
    """
    return resource_units if channel == "ofdma" and not optical else 1


def on_air_fraction(share: float, units: int) -> float:
    """Fraction of the elapsed time a sender with ``share`` (0..1] of a band of ``units`` units is on the air.

    ``min(1, share units)``: a link holding one unit or more transmits all the time; with more links than units
    each holds a unit for ``share units`` of the time.
    """
    return min(1.0, share * units)


def held_band_fraction(share: float, units: int) -> float:
    """Fraction of the band a sender with ``share`` (0..1] holds while it is on the air: ``max(share, 1 / units)``."""
    return max(share, 1.0 / units)


def tx_power_w(band_fraction: float, fixed_w: float, full_w: float) -> float:
    """Electrical transmit power at a fraction (0..1] of the band, constant power spectral density, W.

    Parameters
    ----------
    band_fraction : float
        Fraction of the band held while on the air.
    fixed_w : float
        The part drawn whatever the bandwidth (transceiver, baseband, amplifier bias), W.
    full_w : float
        The draw over the whole band at full output power, W (at least ``fixed_w``).
    """
    return fixed_w + (full_w - fixed_w) * band_fraction


def tx_energy_j(on_air_s: float, band_s: float, fixed_w: float, full_w: float) -> float:
    """Energy of a transmission that was ``on_air_s`` on the air with ``band_s`` band-seconds, J.

    ``fixed_w on_air_s + (full_w - fixed_w) band_s``: :func:`tx_power_w` integrated over the time on the air
    (``band_s`` is the integral of the band fraction held over that time, the elapsed time times the share).
    """
    return fixed_w * on_air_s + (full_w - fixed_w) * band_s


def message_tx_energy_j(bits: float, rate_bps: float, share: float, units: int, fixed_w: float, full_w: float,
                        model: TxEnergyModel = "on_air") -> float:
    """Transmit energy of ``bits`` sent at one ``share`` of a band of ``units`` units, J (closed form).

    ``on_air``: ``bits / rate_bps (fixed_w / max(share, 1 / units) + full_w - fixed_w)``; ``elapsed``:
    ``full_w bits / (share rate_bps)``.

    Parameters
    ----------
    bits : float
        Bits sent, retransmissions included, bit.
    rate_bps : float
        Full-band rate of the link, bit/s.
    share, units, fixed_w, full_w
        As :func:`on_air_fraction` and :func:`tx_power_w`.
    model : {"on_air", "elapsed"}
        The energy model.
    """
    elapsed_s = bits / (share * rate_bps)
    if model == "elapsed":
        return full_w * elapsed_s
    return tx_energy_j(elapsed_s * on_air_fraction(share, units), elapsed_s * share, fixed_w, full_w)


class RadioDraw(NamedTuple):
    """What a radio draws from its battery: ``power_w`` (W) for ``duration_s`` (s)."""

    power_w: float
    duration_s: float


#: Nothing drawn
NO_DRAW = RadioDraw(0.0, 0.0)


@dataclass(frozen=True)
class RadioPower:
    """A robot radio's power draws and the model that charges them.

    Attributes
    ----------
    model : {"on_air", "elapsed"}
        ``comms.tx_energy_model``.
    tx_full_w : float
        Transmit draw over the whole band at full output power (``robots.radio_tx_power_w``), W.
    tx_fixed_w : float
        The part of it drawn whatever the bandwidth (``robots.radio_tx_fixed_power_w``), W.
    rx_w : float
        Receive draw (``robots.radio_rx_power_w``), W.
    optical_tx_w : float or None
        Draw of the optical data terminal while on the air, W; ``None``: an optical sender is charged the radio's
        draws (``relays.optical_energy: radio``).
    """

    model: TxEnergyModel
    tx_full_w: float
    tx_fixed_w: float
    rx_w: float
    optical_tx_w: float | None = None

    def __post_init__(self) -> None:
        if self.model not in TX_ENERGY_MODELS:
            raise ValueError(f"tx_energy_model must be one of {TX_ENERGY_MODELS}, got {self.model!r}")
        if not 0.0 <= self.tx_fixed_w <= self.tx_full_w:
            raise ValueError(f"the fixed transmit draw {self.tx_fixed_w} W must lie in [0, {self.tx_full_w}] W")
        if self.optical_tx_w is not None and not self.optical_tx_w >= 0.0:
            raise ValueError(f"the optical terminal's draw must be at least 0 W, got {self.optical_tx_w}")

    def optical_draw(self, elapsed_s: float, on_air_s: float) -> RadioDraw:
        """The laser terminal's draw for ``elapsed_s`` (s) sent on the optical link, ``on_air_s`` of it on the air.

        :attr:`optical_tx_w` for the elapsed time (``elapsed``) or the time on the air (``on_air``); nothing
        without a terminal draw (an optical sender is then charged :meth:`tx_draw`).
        """
        duration_s = elapsed_s if self.model == "elapsed" else on_air_s
        if self.optical_tx_w is None or duration_s <= 0.0:
            return NO_DRAW
        return RadioDraw(self.optical_tx_w, duration_s)

    def tx_draw(self, elapsed_s: float, on_air_s: float, band_s: float) -> RadioDraw:
        """The sender's draw for a transmission of ``elapsed_s`` (s) with ``on_air_s`` on the air and ``band_s``.

        ``elapsed``: the full-band power for the elapsed time; ``on_air``: the mean power of
        :func:`tx_energy_j` over the time on the air (nothing when it was never on the air).
        """
        if self.model == "elapsed":
            return RadioDraw(self.tx_full_w, elapsed_s)
        if on_air_s <= 0.0:
            return NO_DRAW
        return RadioDraw(tx_energy_j(on_air_s, band_s, self.tx_fixed_w, self.tx_full_w) / on_air_s, on_air_s)

    def rx_draw(self, elapsed_s: float, on_air_s: float) -> RadioDraw:
        """The receiver's draw while its sender sends: the receive power for the elapsed time or the time on the air."""
        return RadioDraw(self.rx_w, elapsed_s if self.model == "elapsed" else on_air_s)
