"""Shared pieces of the scenario schema: the strict base model and the field helper.

Every key of a scenario carries its unit in its name and, for the generated reference
(``docs/scenarios.md``), in the ``unit`` entry of its field metadata.  Every key also says where its
default comes from, in the ``source`` entry (see :func:`source_kind`):

- ``paper <where>``: the reference paper (Kalita et al., "Path Planning and Navigation Inside Off-World
  Lava Tubes and Caves"), by section, table, figure or abstract (``paper Table I``, ``paper §VI.C``);
- a public reference named by one of the short names of :data:`PUBLIC_SOURCES`;
- ``assumed: <reason>``: a number or choice the paper does not give, with the one-line reason for it;
- ``n/a: <reason>``: only for keys with no default (required keys) and for whole sections, whose keys
  carry their own sources.
"""

from __future__ import annotations

from typing import Any, Final, Literal

from pydantic import BaseModel, ConfigDict, Field
from pydantic.config import JsonDict

#: Public references a ``source`` may name, by the short name it starts with, and their full reference.
PUBLIC_SOURCES: Final[dict[str, str]] = {
    "Olhoeft and Strangway 1975": "G. R. Olhoeft and D. W. Strangway, Dielectric properties of the first 100 "
                                  "meters of the Moon, Earth and Planetary Science Letters 24(3), 394-404 "
                                  "(1975): relative permittivity 1.919^rho of Apollo samples, rho the bulk "
                                  "density in g/cm^3",
    "NASA Planetary Fact Sheet": "NASA Goddard Space Flight Center, Planetary Fact Sheet (Moon, Mars, Earth): "
                                 "surface gravity and orbital semi-major axis",
    "IEEE 802.3": "IEEE Std 802.3 (Ethernet), 100BASE-FX: 100 Mbit/s over a pair of optical fibres",
    "Xu, Gerla and Bae 2002": "K. Xu, M. Gerla and S. Bae, How effective is the IEEE 802.11 RTS/CTS handshake "
                              "in ad hoc networks?, Proc. IEEE GLOBECOM 2002, 72-76: interference range "
                              "d x SIR_min^(1/n), 1.78 d for a 10 dB threshold and the two-ray ground model",
    "Gupta and Kumar 2000": "P. Gupta and P. R. Kumar, The capacity of wireless networks, IEEE Transactions on "
                            "Information Theory 46(2), 388-404 (2000): the protocol model of interference",
    "Corning SMF-28": "Corning SMF-28 single-mode fibre data sheet: effective group index 1.4676 at 1310 nm",
    "3GPP TS 36.213": "3GPP TS 36.213, E-UTRA Physical layer procedures, section 5.1.1.1: PUSCH transmit power "
                      "min(P_CMAX, 10 log10(M_PUSCH) + P_O_PUSCH + alpha PL + Delta_TF + f) dBm, M_PUSCH the "
                      "resource blocks held: constant power per block, output in proportion to the band held",
    "IEC 60950-21": "IEC 60950-21, Information technology equipment - Safety - Part 21: Remote power feeding "
                    "(RFT-V circuits: up to 400 V DC between conductors)",
    "ASTM B258": "ASTM B258, Standard Specification for Standard Nominal Diameters and Cross-Sectional Areas of "
                 "AWG Sizes of Solid Round Wires Used as Electrical Conductors: AWG 30 is 0.2546 mm, 0.0509 "
                 "mm^2, so 0.3386 ohm/m with annealed copper's 1.7241e-8 ohm m at 20 C (IACS)",
}

#: How a paper citation names the place it cites (after ``paper ``).
PAPER_PLACES: Final[tuple[str, ...]] = ("§", "Table ", "Fig. ", "abstract")

SourceKind = Literal["paper", "public", "assumed", "n/a"]


def source_kind(source: str) -> SourceKind | None:
    """Classify a field's ``source``; ``None`` when it is neither a citation nor a stated assumption.

    Parameters
    ----------
    source : str
        The ``source`` of a field, e.g. ``"paper Table I"`` or ``"assumed: a 15 cm tile"``.

    Returns
    -------
    SourceKind or None
        ``"paper"`` (``paper`` then a place of :data:`PAPER_PLACES`), ``"public"`` (starts with a short
        name of :data:`PUBLIC_SOURCES`), ``"assumed"`` (``assumed:`` then a reason), ``"n/a"``
        (``n/a:`` then a reason) or ``None``.
    """
    if source.startswith("paper ") and source[len("paper "):].startswith(PAPER_PLACES):
        return "paper"
    if any(source == name or source.startswith((f"{name}:", f"{name} ")) for name in PUBLIC_SOURCES):
        return "public"
    for prefix, kind in (("assumed:", "assumed"), ("n/a:", "n/a")):
        if source.startswith(prefix) and source[len(prefix):].strip():
            return kind  # type: ignore[return-value]
    return None


class StrictModel(BaseModel):
    """Base of every scenario section: unknown keys, NaN/inf and type coercion are refused."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True, allow_inf_nan=False,
                              validate_default=True)


def field(default: Any, description: str, unit: str = "", source: str = "", bounds: str = "",
          **constraints: Any) -> Any:
    """Declare a scenario key with its default, meaning, unit and the source of its default.

    Parameters
    ----------
    default : Any
        Default value (use ``...`` for required keys).
    description : str
        One-line meaning, shown in ``docs/scenarios.md``.
    unit : str
        Unit symbol (``m``, ``s``, ``kg``, ``Hz``, ``dBm``...), empty for dimensionless keys.
    source : str
        Where the default comes from (see :func:`source_kind`), shown in ``docs/scenarios.md``; a test
        refuses a key without one.
    bounds : str
        Why the bounds in ``constraints`` are where they are (a value a physicist would accept lies inside
        them, and a run with any value inside ends in bounded time and memory), shown in ``docs/scenarios.md``;
        a test refuses a numeric key without bounds on both sides or without this reason.
    **constraints
        Passed to :func:`pydantic.Field` (``gt``, ``ge``, ``le``, ``min_length``...).
    """
    extra: JsonDict | None = None
    if unit or source or bounds:
        extra = {}
        if unit:
            extra["unit"] = unit
        if source:
            extra["source"] = source
        if bounds:
            extra["bounds"] = bounds
    if isinstance(default, list | dict):
        return Field(default_factory=lambda: type(default)(default), description=description,
                     json_schema_extra=extra, **constraints)
    return Field(default, description=description, json_schema_extra=extra, **constraints)
