"""``spherex-des budget transfer``: time to move a data product over K store-and-forward hops (Fig. 4).

The answer is the bundled scenarios' channel (their ``comms`` defaults: one OFDMA band shared by every
active link, half-duplex relays, the ``mcs`` rate of a link of ``--hop-m`` metres), simulated on a static
chain; every other model is printed beside it, each named, so a reader sees which one answers.
"""

from __future__ import annotations

import argparse
import json
import math
import re
from typing import Any

from rich.table import Table

from spherex_des.commands.context import EXIT_OK, Context, bad_input

MAX_HOPS = 1000
#: Size units: SI (the paper's 1 MB = 10^6 B) and binary.
SIZE_UNITS = {"b": 1, "kb": 10**3, "mb": 10**6, "gb": 10**9, "kib": 2**10, "mib": 2**20, "gib": 2**30}
_SIZE = re.compile(r"^\s*(\d+(?:\.\d*)?|\.\d+)\s*([A-Za-z]*)\s*$")

#: The models, in the order printed: key, name, how the figure is obtained.
MODELS = (
    ("channel", "bundled channel, one sender", "simulated"),
    ("channel_all_send", "bundled channel, every robot sending", "simulated"),
    ("pipelined", "pipelined store-and-forward, a full-duplex channel per link", "closed form"),
    ("bucket_brigade", "whole-message bucket brigade (paper §V step vi)", "closed form"),
    ("per_link_all_send", "every robot sending, a full-duplex channel per link", "closed form"),
    ("shared_band_all_send", "shared band with every robot sending (airtime bound)", "closed form"),
)


def add_parser(sub: Any) -> None:
    """Register the calculator."""
    p = sub.add_parser("transfer", help="time to move N bytes over K store-and-forward hops, every model named "
                                        "(Fig. 4)")
    p.add_argument("--hops", required=True, metavar="K|A-B", help="number of links, or a range such as 2-20")
    p.add_argument("--size", default=None, metavar="SIZE",
                   help="message size with a unit: B, kB, MB, GB (powers of 10: the paper's 1 MB is 10^6 B) or "
                        "KiB, MiB, GiB (powers of 2); default 1MiB, the bundled scenarios' data product")
    p.add_argument("--size-bytes", type=int, default=None, help="message size, B (instead of --size)")
    p.add_argument("--packet-bits", type=int, default=1024, help="packet size, bit (default 1024)")
    p.add_argument("--hop-m", type=float, default=5.0,
                   help="length of each link, m, for the default rate (default 5, the paper scenarios' range)")
    p.add_argument("--rate-bps", type=float, default=None,
                   help="full-band link rate, bit/s (default: the bundled link budget's mcs rate at --hop-m)")
    p.add_argument("--simulate", action="store_true",
                   help="kept for scripts: the bundled channel is always simulated")
    p.add_argument("--fidelity", choices=["packet", "burst", "fluid", "message"], default=None,
                   help="transport fidelity of the simulated channel (default: as bundled, burst)")
    p.add_argument("--channel", choices=["per_link", "ofdma"], default=None,
                   help="simulated channel: ofdma, one shared band, or per_link, a channel per link (default: as "
                        "bundled, ofdma)")
    p.add_argument("--half-duplex", action=argparse.BooleanOptionalAction, default=None,
                   help="relays do not transmit and receive at once (default: as bundled, half duplex)")
    p.add_argument("--all-send", action="store_true",
                   help="answer with every robot of the chain sending its own message")
    p.add_argument("--json", action="store_true", help="print the figures as JSON")
    p.set_defaults(handler=handle)


def parse_size(text: str) -> int:
    """Bytes in a size such as ``1MB`` (10^6 B), ``1MiB`` (2^20 B), ``512kB`` or ``4096`` (B).

    Raises
    ------
    ValueError
        When the text is not a number with a known unit, or not a whole number of bytes of at least 1.
    """
    match = _SIZE.match(text)
    unit = match.group(2).lower() if match else ""
    if match is None or (unit and unit not in SIZE_UNITS):
        raise ValueError(f"{text!r} is not a size such as 1MB, 1MiB, 512kB or 4096B")
    value = float(match.group(1)) * SIZE_UNITS[unit or "b"]
    if not math.isfinite(value) or value < 1 or abs(value - round(value)) > 1e-6 * max(1.0, value):
        raise ValueError(f"{text!r} is not a whole number of bytes of at least 1")
    return int(round(value))


def _parse_hops(text: str) -> list[int]:
    try:
        if "-" in text:
            lo_s, hi_s = text.split("-", 1)
            lo, hi = int(lo_s), int(hi_s)
        else:
            lo = hi = int(text)
    except ValueError:
        raise bad_input("--hops", f"{text!r} is not a number of links or a range A-B") from None
    if lo < 1 or hi < lo or hi > MAX_HOPS:
        raise bad_input("--hops", f"needs 1 <= A <= B <= {MAX_HOPS}, got {text!r}")
    return list(range(lo, hi + 1))


def _bundled_rate(hop_m: float) -> tuple[float, str]:
    """Full-band rate of a link of ``hop_m`` metres under the bundled link budget and ``rate_model: mcs``."""
    import numpy as np

    from spherex_des.comms.radio import mcs
    from spherex_des.comms.radio.links import link_table
    from spherex_des.scenario.comms import Comms

    cfg = Comms(rate_model="mcs", range_m=2.0 * hop_m)
    table = link_table(np.array([[0.0, 0.0, 0.0], [hop_m, 0.0, 0.0]]), cfg)
    snr = float(table.snr_db[0, 1])
    index = int(mcs.scheme_index(snr, cfg.mcs_margin_db))
    if index < 0:
        raise bad_input("--hop-m", f"no scheme closes a link of {hop_m:g} m (SNR {snr:.1f} dB)")
    name = mcs.IEEE80211_20MHZ[index].name
    return float(table.rate_bps[0, 1]), f"{name} at {hop_m:g} m, SNR {snr:.1f} dB: bundled budget, rate_model mcs"


def _bundled_radio_power() -> Any:
    """The bundled robots' radio draws and transmit-energy model (``robots.radio_*``, ``comms.tx_energy_model``)."""
    from spherex_des.comms.transport.mesh import radio_power_for
    from spherex_des.scenario.comms import Comms

    return radio_power_for(Comms())


def _energy_text(row: dict[str, Any]) -> str:
    """The answer's radio energy in words, with the draws it is charged at."""
    p = row["radio_power"]
    return (f"radio energy: {row['tx_wh']:.4g} Wh sent, {row['rx_wh']:.4g} Wh received, over every robot of the "
            f"chain ({p['model']}: {p['tx_full_w']:g} W over the whole band, {p['tx_fixed_w']:g} W of it fixed; "
            f"{p['rx_w']:g} W receiving; the base draws nothing)")


def _channel_text(args: argparse.Namespace, resource_units: int, scheduler: str) -> str:
    """The simulated channel in words."""
    band = (f"one OFDMA band of {resource_units} resource units, {scheduler} scheduler" if args.channel == "ofdma"
            else "a full-band channel per link")
    return f"{band}, {'half' if args.half_duplex else 'full'}-duplex relays, {args.fidelity} fidelity, lossless"


def _row(hops: int, args: argparse.Namespace, size: int, rate: float) -> dict[str, Any]:
    from spherex_des.comms.analysis.chain import chain_config, simulate_chain  # simpy and networkx: on use
    from spherex_des.comms.analysis.pipeline import (
        all_send_time_s,
        message_pipeline_time_s,
        packet_time_s,
        pipeline_time_s,
        shared_band_all_send_time_s,
    )
    from spherex_des.comms.transport.messages import split_packets  # the transport: on use

    packets, _ = split_packets(size, args.packet_bits)
    cfg = chain_config(rate, args.packet_bits, args.fidelity, args.channel, args.half_duplex)
    power = _bundled_radio_power()
    one = simulate_chain(hops, size, cfg, radio_power=power)
    every = simulate_chain(hops, size, cfg, all_send=True, radio_power=power)
    times = {"channel": one.time_s, "channel_all_send": every.time_s,
             "pipelined": pipeline_time_s(hops, size, args.packet_bits, rate),
             "bucket_brigade": message_pipeline_time_s(hops, size, rate),
             "per_link_all_send": all_send_time_s(hops, size, rate),
             "shared_band_all_send": shared_band_all_send_time_s(hops, size, rate)}
    answer = "channel_all_send" if args.all_send else "channel"
    models = {key: {"name": name, "method": method, "time_s": times[key]} for key, name, method in MODELS}
    for key, res in (("channel", one), ("channel_all_send", every)):
        models[key]["tx_wh"] = sum(res.tx_wh.values())
        models[key]["rx_wh"] = sum(res.rx_wh.values())
    return {"hops": hops, "size_bytes": size, "rate_bps": rate, "time_s": times[answer], "answer": answer,
            "tx_wh": models[answer]["tx_wh"], "rx_wh": models[answer]["rx_wh"],
            "radio_power": {"model": power.model, "tx_full_w": power.tx_full_w, "tx_fixed_w": power.tx_fixed_w,
                            "rx_w": power.rx_w},
            "channel": _channel_text(args, cfg.resource_units, cfg.scheduler), "models": models, "packets": packets,
            "packet_time_s": packet_time_s(args.packet_bits, rate),
            "events": one.events + every.events, "wall_time_s": one.wall_time_s + every.wall_time_s,
            # the closed forms under their former keys
            "analytic_time_s": times["pipelined"], "all_send_analytic_time_s": times["per_link_all_send"],
            "whole_messages_analytic_time_s": times["bucket_brigade"]}


def handle(args: argparse.Namespace, ctx: Context) -> int:
    """Print every model's transfer time (one hop count) or a table of them (a range)."""
    from spherex_des.scenario.comms import Comms  # pydantic: on use

    bundled = Comms()
    for name in ("fidelity", "channel", "half_duplex"):
        if getattr(args, name) is None:
            setattr(args, name, getattr(bundled, name))
    hops = _parse_hops(args.hops)
    if args.size is not None and args.size_bytes is not None:
        raise bad_input("--size", "give --size or --size-bytes, not both")
    if args.size is not None:
        try:
            size = parse_size(args.size)
        except ValueError as exc:
            raise bad_input("--size", str(exc)) from None
    else:
        size = args.size_bytes if args.size_bytes is not None else 2**20
        if size < 1:
            raise bad_input("--size-bytes", "must be at least 1")
    if args.packet_bits < 8:
        raise bad_input("--packet-bits", "must be at least 8")
    if not (math.isfinite(args.hop_m) and 0 < args.hop_m <= 1e6):
        raise bad_input("--hop-m", "must be a positive number of metres, at most 1e6")
    if args.rate_bps is not None and not (math.isfinite(args.rate_bps) and args.rate_bps > 0):
        raise bad_input("--rate-bps", "must be a positive number")
    if args.rate_bps is not None:
        rate, rate_from = args.rate_bps, "--rate-bps"
    else:
        rate, rate_from = _bundled_rate(args.hop_m)
    rows = [_row(k, args, size, rate) for k in hops]
    if args.json:
        for r in rows:
            r["rate_from"] = rate_from
        ctx.out.print(json.dumps(rows[0] if len(rows) == 1 else rows), soft_wrap=True)
        return EXIT_OK
    ctx.out.print(f"{size} B over K links at {rate:.1f} bit/s ({rate_from}), {args.packet_bits}-bit packets",
                  soft_wrap=True)
    answer = rows[0]["answer"]
    if len(rows) == 1:
        r = rows[0]
        ctx.out.print(f"time_s {r['time_s']:.6g}   (answer: {r['models'][answer]['name']}, simulated)",
                      soft_wrap=True)
        ctx.out.print(f"bundled channel: {r['channel']}", soft_wrap=True)
        ctx.out.print(_energy_text(r), soft_wrap=True)
        table = Table(title=f"{r['hops']} hops, every model")
        for col in ("model", "how", "time (s)"):
            table.add_column(col, justify="right" if col == "time (s)" else "left")
        for key, _, _ in MODELS:
            m = r["models"][key]
            table.add_row(m["name"] + (" <- answer" if key == answer else ""), m["method"], f"{m['time_s']:.3f}")
        ctx.out.print(table)
        return EXIT_OK
    ctx.out.print(f"bundled channel: {rows[0]['channel']}", soft_wrap=True)
    ctx.out.print("radio energy of the answer (Wh sent / received): "
                  + ", ".join(f"{r['hops']} hop{'' if r['hops'] == 1 else 's'} {r['tx_wh']:.4g} / {r['rx_wh']:.4g}"
                              for r in rows), soft_wrap=True)
    table = Table(title=f"Time to move {size} B over K hops (s); the answer: {rows[0]['models'][answer]['name']}")
    table.add_column("hops", justify="right")
    for key, name, method in MODELS:
        table.add_column(f"{name}; {method}" + (" <- answer" if key == answer else ""), justify="right")
    for r in rows:
        table.add_row(str(r["hops"]), *(f"{r['models'][key]['time_s']:.3f}" for key, _, _ in MODELS))
    ctx.out.print(table)
    return EXIT_OK
