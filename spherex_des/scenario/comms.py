"""``comms``: the radio mesh that carries data products to Base 0."""

from __future__ import annotations

from typing import Literal

from pydantic import model_validator

from spherex_des.comms.fidelity import Fidelity
from spherex_des.comms.radio.kinds import BudgetVariant, TunnelCutoff, TunnelPolarization
from spherex_des.comms.radio.tx_power import TxEnergyModel
from spherex_des.comms.radio.weights import RoutingWeight
from spherex_des.scenario.base import StrictModel, field


class Comms(StrictModel):
    """Link budget, link model, routing, OFDMA channel and packet transport."""

    # -- which links exist ------------------------------------------------------------------------
    link_model: Literal["disk", "free_space", "log_distance", "tunnel"] = field(
        "disk", "disk: a link exists closer than range_m (the paper's planner); free_space / log_distance: "
        "a link exists where the received power closes the link budget (see link_budget); tunnel: the same "
        "budget with the loss of the tube as a lossy dielectric waveguide along the free path between the "
        "radios, round bends (the tunnel_* keys; rock_model does not apply)",
        source="paper §VI.C: communication range of 5 units")
    range_m: float = field(5.0, "Link range of the disk model (the paper's planner uses 5 m)", "m", gt=0.0, le=1e7,
                           source="paper §VI.C: communication range of 5 units",
                           bounds="10,000 km: beyond any radio link on a planetary surface")
    path_loss_exponent: float = field(3.0, "Exponent n of the log-distance model (2 is free space)", "",
                                      ge=1.0, le=8.0,
                                      source="assumed: between free space (2) and obstructed indoors (4-6)",
                                      bounds="1 (ducted) to 8 (heavily obstructed)")
    reference_distance_m: float = field(1.0, "Reference distance d0 of the log-distance model (free space "
                                        "below it)", "m", gt=0.0,
                                        source="assumed: the usual 1 m d0 of short-range links",
                                        le=1e4, bounds="10 km: far beyond any link in a tube")
    # -- tunnel link model ------------------------------------------------------------------------
    tunnel_wall_permittivity: float = field(
        7.0, "Relative permittivity of the tube's walls (tunnel model); Apollo samples give 1.919^rho, 7.0 for "
        "dense basalt of about 3.0 g/cm^3 (the density is assumed)", "", gt=1.0, le=100.0,
        bounds="above vacuum; 100 exceeds any rock (water is 80)",
        source="Olhoeft and Strangway 1975: eps = 1.919^rho at rho = 3.0 g/cm^3")
    tunnel_wall_loss_tangent: float = field(
        0.0, "Loss tangent of the wall rock (tunnel model; eps* = eps (1 - j tan_delta))", "", ge=0.0, le=10.0,
        bounds="lossless to far lossier than any dry rock",
        source="assumed: lossless walls (Emslie); tan_delta enters at second order")
    tunnel_polarization: TunnelPolarization = field(
        "worst", "Electric field of the guided EH11 mode (tunnel model): horizontal (across the width), vertical, "
        "or worst (the one that loses more)", source="assumed: a hopping robot lands in any orientation")
    tunnel_cutoff: TunnelCutoff = field(
        "eh11", "Cut-off of a cross-section (tunnel model): eh11, (c/2) sqrt(1/w^2 + 1/h^2), the dominant mode "
        "of the dielectric guide; pec, c / (2 max(w, h)), a perfectly conducting guide's TE10 (a lower bound)",
        source="assumed: the dominant mode's transverse wavenumbers pi/w and pi/h")
    tunnel_bend_loss_db_per_deg: float = field(
        0.2, "Extra loss per degree the radio's path turns round a bend (tunnel model)", "dB/deg", ge=0.0,
        le=10.0, bounds="none to 900 dB a right angle: opaque",
        source="assumed: 18 dB a right-angle turn; no lava-tube measurement")
    tunnel_grid_m: float = field(
        0.5, "Cell of the coarse grid on which the tunnel model measures cross-sections and finds paths", "m",
        gt=0.0, le=10.0, bounds="a grid coarser than 10 m misses the tube's walls",
        source="assumed: a tenth of the narrowest bundled tube")
    rock_model: Literal["none", "attenuate", "block"] = field(
        "none", "Rock on the straight line between two radios (exact traversal of the cave grid): ignored, adds "
        "rock_loss_db_per_m per metre of rock, or removes the link (every bundled scenario sets block)",
        source="paper §VI.C: the range test ignores rock")
    rock_loss_db_per_m: float = field(25.0, "Extra path loss per metre of rock crossed (attenuate model)",
                                      "dB/m", ge=0.0, source="assumed: a metre of rock cuts most links",
                                      le=1e4, bounds="10 dB per mm: rock is opaque long before")
    skylight_link: bool = field(
        True, "Base 0 (pit rim) and Base 1 (pit floor) always see each other up the skylight",
        source="paper §VI, Fig. 5: Base 1 relays to Base 0")
    # -- link budget (Table I) --------------------------------------------------------------------
    link_budget: BudgetVariant = field(
        "consistent", "consistent: every loss (pointing loss too) comes off the one received power that sets "
        "the range, the SNR, the rate and the error rate, and a link closes where that power reaches the "
        "sensitivity and the SNR the slowest rate needs; paper: Table I's range without the pointing loss "
        "(498.2 m), Table II's SNR with it. Changes which links exist for the free_space and log_distance "
        "models, not the disk model", source="assumed: Table I's range omits Table II's pointing loss")
    tx_power_dbm: float = field(25.0, "Transmitted power (Table I)", "dBm", ge=-50.0, le=60.0, source="paper Table I",
                                bounds="10 nW to 1 kW")
    antenna_gain_db: float = field(1.0, "Antenna gain of the link, the patch's worst direction (Table I)",
                                   "dB", ge=-30.0, le=40.0, source="paper Table I, §V: patch's least gain",
                                   bounds="a lossy stub to a large dish")
    rx_sensitivity_dbm: float = field(-80.0, "Receiver sensitivity (Table I)", "dBm", ge=-200.0, le=0.0,
                                      source="paper Table I",
                                      bounds="-200 dBm is far below thermal noise; 0 dBm a deaf receiver")
    frequency_hz: float = field(2.4e9, "Carrier frequency (Table I)", "Hz", ge=1e3, source="paper Table I",
                                le=3e12, bounds="1 kHz to 3 THz: the radio spectrum")
    losses_db: float = field(12.0, "Cable (3 dB) and cave channel (9 dB) losses (Table I)", "dB", ge=0.0,
                             source="paper Table I, §V: 3 dB cable + 9 dB cave",
                             le=300.0, bounds="no link closes past 300 dB of losses")
    # -- capacity (Table II) ----------------------------------------------------------------------
    noise_temperature_k: float = field(200.0, "System noise temperature (Table II)", "K", ge=1.0,
                                       source="paper Table II",
                                       le=1e6, bounds="1 K (a cooled receiver) to 1e6 K (far hotter than any receiver)")
    bandwidth_hz: float = field(20_000.0, "Channel bandwidth (Table II)", "Hz", ge=1.0, source="paper Table II",
                                le=1e10, bounds="1 Hz to 10 GHz: narrower or wider than any radio channel")
    pointing_loss_db: float = field(18.0, "Antenna pointing loss (Table II)", "dB", ge=0.0, source="paper Table II",
                                    le=300.0, bounds="no link closes past 300 dB of losses")
    min_ebn0_db: float = field(10.0, "Minimum Eb/N0 for reception (Table II); caps the rate", "dB",
                               source="paper Table II",
                               ge=-1.6, le=40.0,
                               bounds="the Shannon limit (-1.59 dB) to far above any modem's need")
    rate_model: Literal["fixed", "shannon", "mcs"] = field(
        "fixed", "fixed: every link carries rate_bps; shannon: each link's rate from its SNR, capped so "
        "that Eb/N0 >= min_ebn0_db (an upper bound); mcs: the fastest IEEE 802.11 HT/VHT scheme the link's "
        "SNR closes, efficiency x bandwidth, no link below the slowest", source="assumed: one modem rate on "
        "every link")
    mcs_margin_db: float = field(2.0, "Implementation margin added to every scheme's required SNR (mcs rate "
                                 "model)", "dB", ge=0.0, le=40.0,
                                 source="assumed: a flight radio 2 dB short of 802.11's minimum receiver",
                                 bounds="40 dB: more margin than any link budget holds")
    mcs_per_slope_db: float = field(2.0, "SNR step that lowers a scheme's packet error rate tenfold (mcs rate "
                                    "model's waterfall)", "dB", gt=0.0, le=20.0,
                                    source="assumed: coded OFDM falls about a decade per 2 dB",
                                    bounds="20 dB per decade is far shallower than any code's waterfall")
    rate_bps: float = field(20_000.0, "Full-band data rate of every link (fixed rate model)", "bit/s", ge=1.0,
                            source="assumed: 1 bit/s per Hz of the 20 kHz band (paper Table II)",
                            le=1e11, bounds="1 bit/s to 100 Gbit/s: slower or faster than any radio")
    # -- data and packets -------------------------------------------------------------------------
    data_product_bytes: int = field(1_048_576, "Size of the data product made by each scan (1 MiB)", "B",
                                    ge=1, source="paper Table II, Fig. 4: 1 MB (taken as 2^20 B)",
                                    le=1_073_741_824, bounds="1 GiB: a scan and a panorama are MBs")
    packet_bits: int = field(1024, "Packet size (Table II)", "bit", ge=8, source="paper Table II",
                             le=8_388_608, bounds="8 bits to 1 MiB, 802.11ac's longest aggregate frame")
    packet_error_rate: float | None = field(
        None, "Fixed packet error rate of every link; null: from the link's SNR (mcs: the chosen scheme's "
        "waterfall; fixed and shannon: uncoded BPSK at the link's Eb/N0)", "",
        ge=0.0, lt=1.0, source="assumed: uncoded BPSK; the paper names no code",
        bounds="a link that loses every packet carries nothing")
    arq_max_retries: int = field(7, "Retransmissions of a failed packet before its message is dropped", "",
                                 ge=0, le=1000, source="assumed: as Wi-Fi's usual retry limit of 7",
                                 bounds="1000 retries: far beyond any MAC's limit (Wi-Fi: 7)")
    # -- channel access ---------------------------------------------------------------------------
    channel: Literal["ofdma", "per_link"] = field(
        "ofdma", "ofdma: all active links share one band of resource units; per_link: every link has a "
        "full-band channel of its own (the paper's Fig. 4 assumption)", source="paper §V: OFDMA")
    resource_units: int = field(64, "OFDMA resource units (subcarrier groups) the band is divided into", "",
                                ge=1, le=4096, source="assumed: 64 subcarrier groups; the paper gives none (§V)",
                                bounds="4096: more than 802.11ax's 1992 tones in 160 MHz")
    collision_domain: Literal["one", "interference"] = field(
        "one", "ofdma channel: one: every active link of the mesh shares one band (one collision domain, "
        "cave distances far below the radio range); interference: links conflict only where a transmitter of "
        "one is within interference_range_factor x the link range of a radio of the other with no rock "
        "between them as the link model decides (protocol model), and links that do not conflict reuse the "
        "same units (docs/design-comms.md)", source="paper §V: one OFDMA network")
    interference_range_factor: float = field(
        1.78, "Interference range over the communication range (collision_domain: interference): a radio "
        "within it of a receiver or transmitter of another link keeps that link off its units", "",
        ge=1.0, le=100.0,
        source="Xu, Gerla and Bae 2002: 10 dB SIR over two-ray ground (n = 4)",
        bounds="below 1 a receiver would not be disturbed by a radio it can decode; beyond 100 ranges every "
               "link of any cave conflicts (one domain)")
    scheduler: Literal["work_conserving", "equal", "backlog"] = field(
        "work_conserving", "Share of the band per link: work_conserving: the links whose sender has bits queued "
        "share all the units equally (a link with nothing to send leaves its units to those with data, so the "
        "band is never idle while a bit waits); equal: every link at whose sender a message is present holds an "
        "equal share, used or not (a reservation per message: the variant before the work-conserving default); "
        "backlog: as equal, in proportion to the bits each has queued",
        source="assumed: as an 802.11ax AP deals RUs to stations with data queued")
    half_duplex: bool = field(
        True, "A relay does not transmit and receive at once (per_link channel; OFDMA shares are disjoint "
        "resource units, so it holds there by construction)",
        source="assumed: one radio cannot send and receive on one band")
    fidelity: Fidelity = field(
        "burst", "packet: one event per packet transmission (reference); burst: trains of packets on an "
        "unchanged allocation in one step (exact, faster); fluid: each node a fluid FIFO of message bits "
        "(a message's last bit leaves each hop up to one packet time early); message: the paper's store "
        "and forward of whole messages (a relay sends a message once all of it has arrived; fastest)",
        source="assumed: same delivery times as packet, faster")
    tx_energy_model: TxEnergyModel = field(
        "on_air", "How a radio's energy is charged: on_air: for the time the sender is on the air (holding units; "
        "with more links than units it holds one for part of the time), at robots.radio_tx_fixed_power_w plus a "
        "radiated part that scales with the bandwidth held (constant power spectral density), and the receiver "
        "for the same time; elapsed: robots.radio_tx_power_w for all the time the message takes at its share, "
        "whether on the air or not (the earlier model, which overbooks a shared band)",
        source="3GPP TS 36.213: PUSCH power grows 10 log10(M) with M resource blocks")
    # -- routing ----------------------------------------------------------------------------------
    routing_weight: RoutingWeight = field(
        "signal", "Dijkstra edge cost: path loss in dB (the paper's signal-strength cost), expected "
        "transmission time of a packet, one per hop, or link length",
        source="paper §V: cost from signal strength (step iii)")
    unreachable_policy: Literal["hold", "drop"] = field(
        "hold", "Packets with no route to the destination are held (store-carry-forward) or their message "
        "is dropped", source="assumed: store-carry-forward loses no data")

    @model_validator(mode="after")
    def _interference_needs_a_range(self) -> Comms:
        if self.collision_domain == "interference" and self.link_model == "tunnel":
            raise ValueError("comms.collision_domain: interference needs a link model with a finite range "
                             "(link_model: tunnel has none); use collision_domain: one")
        return self
