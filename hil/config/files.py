"""Schemas of the five configuration files and of the aerodynamic table file."""

from __future__ import annotations

from .schema import Field

F = Field
BIG = 1.0e9


def vec3(lo: float = -100.0, hi: float = 100.0) -> Field:
    return F("floats", lo, hi, length=3)


def _range2(lo: float, hi: float) -> Field:
    return F("floats", lo, hi, length=2, increasing=True)


AIRCRAFT = {
    "schema": F("str", choices=("tailhook.aircraft/1",)),
    "mass": {
        "mass_kg": F("float", 100.0, 1.0e6),
        "ixx_kg_m2": F("float", 1.0, 1.0e9),
        "iyy_kg_m2": F("float", 1.0, 1.0e9),
        "izz_kg_m2": F("float", 1.0, 1.0e9),
        "ixz_kg_m2": F("float", -1.0e9, 1.0e9),
    },
    "geometry": {
        "wing_area_m2": F("float", 0.1, 2000.0),
        "mean_chord_m": F("float", 0.01, 100.0),
        "span_m": F("float", 0.1, 200.0),
    },
    "aero": {"tables": F("str")},
    "engine": {
        "thrust_mil_N": F("float", 0.0, 1.0e7),
        "spool_time_constant_s": F("float", 1.0e-3, 60.0),
        "thrust_point_m": vec3(),
    },
    "gear": {"nose_m": vec3(), "main_left_m": vec3(), "main_right_m": vec3()},
    "hook": {
        "pivot_m": vec3(),
        "length_m": F("float", 0.1, 20.0),
        "deployed_angle_deg": F("float", 0.0, 90.0),
    },
}

PID = F("pid")

CONTROL = {
    "schema": F("str", choices=("tailhook.control/1",)),
    "outer_loop": {"alpha": PID, "roll": PID, "sideslip": PID},
    "inner_loop": {"pitch_rate": PID, "roll_rate": PID, "yaw_rate": PID},
    "rate_command_limits": {
        "pitch_rate_dps": F("float", 0.1, 360.0),
        "roll_rate_dps": F("float", 0.1, 720.0),
        "yaw_rate_dps": F("float", 0.1, 360.0),
    },
    "derivative_filter": {"time_constant_s": F("float", 1.0e-4, 10.0)},
    "surfaces": {
        "elevator_deg": _range2(-90.0, 90.0),
        "elevator_rate_dps": F("float", 0.1, 1000.0),
        "aileron_deg": _range2(-90.0, 90.0),
        "aileron_rate_dps": F("float", 0.1, 1000.0),
        "rudder_deg": _range2(-90.0, 90.0),
        "rudder_rate_dps": F("float", 0.1, 1000.0),
        "flap_deg": _range2(-90.0, 90.0),
        "flap_rate_dps": F("float", 0.1, 1000.0),
        "throttle": _range2(0.0, 2.0),
        "actuator_time_constant_s": F("float", 1.0e-4, 5.0),
        "flap_time_constant_s": F("float", 1.0e-4, 5.0),
    },
    "guidance": {
        "path_gains": PID,
        "path_error_limit_m": F("float", 0.1, 1000.0),
        "lineup_gains": PID,
        "roll_command_limit_deg": F("float", 0.0, 60.0),
        "airspeed_gains": PID,
        "surface_lock_hook_height_m": F("float", 0.0, 100.0),
    },
}

CARRIER = {
    "schema": F("str", choices=("tailhook.carrier/1",)),
    "ship": {
        "steaming_speed_mps": F("float", 0.0, 25.0),
        "heading_deg": F("float", -360.0, 360.0),
        "start_north_m": F("float", -BIG, BIG),
        "start_east_m": F("float", -BIG, BIG),
    },
    "deck": {
        "height_above_cg_m": F("float", 0.0, 100.0),
        "ramp_x_m": F("float", -500.0, 500.0),
        "ramp_y_m": F("float", -100.0, 100.0),
        "angled_deck_deg": F("float", -30.0, 30.0),
        "landing_area_length_m": F("float", 10.0, 500.0),
        "landing_area_width_m": F("float", 5.0, 100.0),
    },
    "wires": {"distance_from_ramp_m": F("floats", 0.0, 500.0, min_length=1, increasing=True)},
    "approach": {"aim_point_from_ramp_m": F("float", 0.0, 500.0)},
}

DOF_MOTION = {
    "rms": F("float", 0.0, 100.0),
    "period_s": F("float", 0.5, 1000.0),
    "damping": F("float", 0.005, 2.0),
}

ENVIRONMENT = {
    "schema": F("str", choices=("tailhook.environment/1",)),
    "seed": F("int", 0, 2**63 - 1),
    "atmosphere": {"air_density_kg_m3": F("float", 0.01, 2.0)},
    "wind_over_deck": {
        "speed_mps": F("float", 0.0, 60.0),
        "angle_deg": F("float", -180.0, 180.0),
    },
    "air_wake": {
        "enabled": F("bool"),
        "free_air": F("bool"),
        "burble": F("bool"),
        "periodic": F("bool"),
        "random": F("bool"),
        "free_air_sigma_u_mps": F("float", 0.0, 20.0),
        "free_air_sigma_v_mps": F("float", 0.0, 20.0),
        "free_air_sigma_w_mps": F("float", 0.0, 20.0),
        "free_air_scale_m": F("float", 0.1, 10000.0),
        "burble_x_m": F("floats", -10000.0, 1000.0, min_length=2, increasing=True),
        "burble_u_over_wod": F("floats", -1.0, 1.0, min_length=2),
        "burble_w_over_wod": F("floats", -1.0, 1.0, min_length=2),
        "periodic_u_coeffs": F("floats", -100.0, 100.0, length=2),
        "periodic_w_coeffs": F("floats", -100.0, 100.0, length=2),
        "periodic_range_m": F("float", 0.0, 10000.0),
        "random_x_m": F("floats", -10000.0, 1000.0, min_length=2, increasing=True),
        "random_sigma_over_wod": F("floats", 0.0, 1.0, min_length=2),
        "random_tau_s": F("floats", 1.0e-3, 1000.0, min_length=2),
    },
    "deck_motion": {
        "enabled": F("bool"),
        **{dof: dict(DOF_MOTION) for dof in ("surge", "sway", "heave", "roll", "pitch", "yaw")},
    },
}

SCENARIO = {
    "schema": F("str", choices=("tailhook.scenario/1",)),
    "approach": {
        "duration_s": F("float", 0.1, 3600.0),
        "dt_s": F("float", 1.0e-5, 0.05),
        "environment_interval_s": F("float", 1.0e-5, 1.0),
        "log_interval_s": F("float", 1.0e-5, 10.0),
        "airspeed_mps": F("float", 20.0, 200.0),
        "alpha_deg": F("float", -5.0, 25.0),
        "glide_slope_deg": F("float", 0.5, 10.0),
        "start_height_m": F("float", 1.0, 3000.0),
        "level_flight_s": F("float", 0.0, 600.0),
        "engagement_threshold_m": F("float", 0.0, 10.0),
        "stabilised_after_s": F("float", 0.0, 600.0),
    },
    "trim": {
        "duration_s": F("float", 0.1, 3600.0),
        "dt_s": F("float", 1.0e-5, 0.05),
        "environment_interval_s": F("float", 1.0e-5, 1.0),
        "log_interval_s": F("float", 1.0e-5, 10.0),
        "airspeed_mps": F("float", 20.0, 200.0),
        "pitch_deg": F("float", -45.0, 45.0),
        "roll_deg": F("float", -90.0, 90.0),
        "altitude_m": F("float", 10.0, 20000.0),
        "alpha_deg": F("float", -5.0, 25.0),
        "settle_roll_deg": F("float", 0.0, 10.0),
        "settle_rate_dps": F("float", 0.0, 10.0),
    },
}

COEFFICIENTS = ("CD", "CY", "CL", "Cl", "Cm", "Cn")
CONTROL_AXES = ("elevator", "aileron", "rudder", "flap")
ANGLE_GRID = F("floats", -180.0, 180.0, min_length=2, increasing=True)
TABLE = F("floats", -100.0, 100.0)  # used for each row of a 2-D table

AERO = {
    "schema": F("str", choices=("tailhook.aero/1",)),
    "grid": {
        "alpha_deg": ANGLE_GRID,
        "beta_deg": ANGLE_GRID,
        **{f"{c}_deg": ANGLE_GRID for c in CONTROL_AXES},
    },
    # 2-D tables are checked for shape by the loader (rows x columns), values by TABLE per row.
    "base": {c: {"values": F("table")} for c in COEFFICIENTS},
    **{axis: {c: {"values": F("table")} for c in COEFFICIENTS} for axis in CONTROL_AXES},
    **{f"rate_{k}": {c: TABLE for c in COEFFICIENTS} for k in ("p", "q", "r")},
}
