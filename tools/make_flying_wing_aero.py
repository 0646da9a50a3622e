"""Write the default flying-wing aerodynamic tables, hil/config/data/flying_wing_aero.toml.

The reference paper (Shao et al., IJAE 2025, 6612782) does not publish its coefficients. This script
turns a small, documented derivative set into the coefficient tables the simulator interpolates, so
that every number in the data file has a stated basis and can be regenerated. The simulator never
imports this script: replace the TOML with measured tables and the model follows them.

Run: python tools/make_flying_wing_aero.py [OUT]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

D2R = math.pi / 180.0

ALPHA_DEG = [-10, -5, 0, 5, 10, 12, 14, 16, 18, 20, 25, 30]
BETA_DEG = [-20, -10, -5, 0, 5, 10, 20]
ELEVATOR_DEG = [-25, -10, 0, 10]
AILERON_DEG = [-35, 0, 35]
RUDDER_DEG = [-30, -15, 0, 15, 30]
FLAP_DEG = [-10, 0, 10, 20, 30, 40]

# Derivative set, per radian (physics.md section 5.2 unless stated). Landing configuration, gear and hook down.
CL0 = 0.18  # [D] camber and elevon reflex; with CL_alpha and the flap it trims at 11.5 deg, 70 m/s, 14 t
CL_ALPHA = 4.0  # physics.md 5.2: 3.7-4.3 for AR ~7
ALPHA_STALL_DEG = 15.0  # [D] end of the linear range; CL_max ~1.45 at 20 deg
CD0 = 0.045  # physics.md 5.2: 0.035-0.06, gear and hook down
K_INDUCED = 0.0565  # 1/(pi e AR), e = 0.8, AR = 7.04
CD_BETA2 = 0.3  # [D] drag growth with sideslip squared
CD_POSTSTALL = 1.0  # [D] extra drag per rad^2 beyond the stall angle
CY_BETA = -0.10  # physics.md 5.2: -0.05..-0.15 (no fin)
CL_BETA_0, CL_BETA_CL = -0.05, -0.03  # Cl_beta = -0.05 - 0.03 CL/1.13 (grows with CL, physics.md 5.2)
# Pitch: the paper's pitch inertia (239 720 kg m^2, Table 2) with its Table 1 pitch gains applied in SI
# units needs pitching moments about six times those of a conventional flying wing (physics.md 5.2
# lists Cm_alpha -0.15..-0.25, Cm_de -0.3..-0.5): with Cm_alpha -1.5 and Cm_de -4.0 the pitch-rate and
# angle-of-attack loops reach damping 0.3 at 4.9 rad/s (README, "Aerodynamic data"), and the ratio
# Cm_de/Cm_alpha = 2.7 keeps the aircraft's angle of attack steady when the surfaces lock near the deck.
CM0 = 0.28  # [D] trims at alpha 11.5 deg, 70 m/s, 14 t with flap ~11 deg and elevator ~-1 deg
CM_ALPHA = -1.5  # [D] see above
CN_BETA = 0.005  # physics.md 5.2: about neutral for a flying wing
# Controls. The "equivalent elevator" is the composite of every pitch effector (paper 2.2.4); its pitch
# effectiveness is set with Cm_alpha above.
CL_DE, CM_DE, CD_DE2 = 0.40, -4.0, 0.05
CL_DA, CN_DA, CD_DA2 = 0.15, -0.01, 0.02  # physics.md 5.2: Cl_da 0.1-0.2; small adverse yaw
CN_DR, CL_DR, CD_DR = 0.12, 0.01, 0.06  # split drag rudder: yaw, a little roll, drag ~ |delta|
CLF, CMF, CDF1, CDF2 = 0.80, -0.25, 0.05, 0.20  # DLC flap pair (LE + TE moved together), physics.md 5.3
# Rate derivatives, per unit of p b/2V, q c/2V, r b/2V.
CL_Q, CM_Q = 3.0, -3.0  # physics.md 5.2: Cm_q -1.5..-3 (tailless)
CL_P = -0.40  # roll damping (physics.md: -0.3..-0.45)
CN_R = -0.03  # weak yaw damping (physics.md: -0.01..-0.05)


def cl_alpha_curve(a: float) -> float:
    """Lift coefficient at zero sideslip and neutral controls; a in rad."""
    a_s = ALPHA_STALL_DEG * D2R
    if a <= a_s:
        return CL0 + CL_ALPHA * a
    # Smooth round-over above the stall angle: parabolic to CL_max at 20 deg, then falling.
    peak = CL0 + CL_ALPHA * a_s + 0.5 * CL_ALPHA * (5.0 * D2R)
    if a <= 20.0 * D2R:
        x = (a - a_s) / (5.0 * D2R)
        return CL0 + CL_ALPHA * a_s + CL_ALPHA * (5.0 * D2R) * (x - 0.5 * x * x)
    return peak - 1.5 * (a - 20.0 * D2R)


def base(coef: str, a: float, b: float) -> float:
    cl = cl_alpha_curve(a)
    if coef == "CL":
        return cl * math.cos(b) ** 2
    if coef == "CD":
        post = max(0.0, a - ALPHA_STALL_DEG * D2R)
        return CD0 + K_INDUCED * cl * cl + CD_BETA2 * b * b + CD_POSTSTALL * post * post
    if coef == "CY":
        return CY_BETA * b
    if coef == "Cl":
        return (CL_BETA_0 + CL_BETA_CL * cl / 1.13) * b
    if coef == "Cm":
        return CM0 + CM_ALPHA * a
    if coef == "Cn":
        return CN_BETA * b
    raise KeyError(coef)


def increment(control: str, coef: str, d: float) -> float:
    table = {
        "elevator": {"CL": CL_DE * d, "Cm": CM_DE * d, "CD": CD_DE2 * d * d},
        "aileron": {"Cl": CL_DA * d, "Cn": CN_DA * d, "CD": CD_DA2 * d * d},
        "rudder": {"Cn": CN_DR * d, "Cl": CL_DR * d, "CD": CD_DR * abs(d)},
        "flap": {"CL": CLF * d, "Cm": CMF * d, "CD": CDF1 * abs(d) + CDF2 * d * d},
    }[control]
    return table.get(coef, 0.0)


def rate(kind: str, coef: str, a: float) -> float:
    cl = cl_alpha_curve(a)
    table = {
        "p": {"Cl": CL_P, "Cn": -cl / 8.0},  # Cn_p ~ -CL/8 (physics.md 5.2)
        "q": {"CL": CL_Q, "Cm": CM_Q},
        "r": {"Cl": cl / 4.0, "Cn": CN_R},  # Cl_r ~ CL/4 (physics.md 5.2)
    }[kind]
    return table.get(coef, 0.0)


COEFS = ["CD", "CY", "CL", "Cl", "Cm", "Cn"]


def fmt_row(values: list[float]) -> str:
    return "[" + ", ".join(f"{v:.5f}" for v in values) + "]"


def render() -> str:
    a_rad = [a * D2R for a in ALPHA_DEG]
    lines = [
        "# Flying-wing UCAV aerodynamic coefficient tables, landing configuration (gear and hook down).",
        "# Written by tools/make_flying_wing_aero.py from the derivative set documented there; every",
        "# derivative's basis (physics.md section 5, or [D] derived) is stated in that script.",
        "# Axes: CD, CY, CL in stability axes (drag along -V, lift normal to V in the body x-z plane,",
        "# side force along body y); Cl, Cm, Cn body-axis moments about the centre of gravity.",
        "# Reference: S = 37 m^2, c = 3.6 m (paper Table 2), b = 16.14 m (Table 2's 8.07 m read as the",
        "# semi-span; physics.md 5.1 shows the full-span reading cannot trim at 11.5 deg).",
        "# Model (paper Eq. 2 structure): C = C0(alpha, beta) + sum over controls dC(alpha, delta)",
        "#   + C_p(alpha) p b/2V + C_q(alpha) q c/2V + C_r(alpha) r b/2V.",
        "# Tables are interpolated linearly and clamped at the grid ends.",
        'schema = "tailhook.aero/1"',
        "",
        "[grid]",
        f"alpha_deg = {fmt_row(ALPHA_DEG)}",
        f"beta_deg = {fmt_row(BETA_DEG)}",
        f"elevator_deg = {fmt_row(ELEVATOR_DEG)}",
        f"aileron_deg = {fmt_row(AILERON_DEG)}",
        f"rudder_deg = {fmt_row(RUDDER_DEG)}",
        f"flap_deg = {fmt_row(FLAP_DEG)}",
    ]
    lines += ["", "# C0(alpha, beta): one row per alpha, one column per beta."]
    for c in COEFS:
        lines.append(f"[base.{c}]")
        lines.append("values = [")
        for a in a_rad:
            lines.append("  " + fmt_row([base(c, a, b * D2R) for b in BETA_DEG]) + ",")
        lines.append("]")
    grids = {"elevator": ELEVATOR_DEG, "aileron": AILERON_DEG, "rudder": RUDDER_DEG, "flap": FLAP_DEG}
    for control, grid in grids.items():
        lines += ["", f"# Increment due to the {control}: one row per alpha, one column per deflection."]
        for c in COEFS:
            lines.append(f"[{control}.{c}]")
            lines.append("values = [")
            for _a in a_rad:
                lines.append("  " + fmt_row([increment(control, c, d * D2R) for d in grid]) + ",")
            lines.append("]")
    for kind in ("p", "q", "r"):
        lines += ["", f"# Rate derivative over alpha, per unit of the non-dimensional {kind} rate."]
        lines.append(f"[rate_{kind}]")
        for c in COEFS:
            lines.append(f"{c} = {fmt_row([rate(kind, c, a) for a in a_rad])}")
    return "\n".join(lines) + "\n"


def main() -> None:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else (
        Path(__file__).resolve().parents[1] / "hil" / "config" / "data" / "flying_wing_aero.toml"
    )
    out.write_text(render())
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
