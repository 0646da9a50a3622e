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
    "aero": {"tables": F("str"), "moment_reference_m": F("floats", -100.0, 100.0, length=3, default=(0.0, 0.0, 0.0))},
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

SCENARIO["arrest"] = {
    "dt_s": F("float", 1.0e-6, 1.0e-2),
    "scheme": F("str", choices=("newmark", "hht", "generalized_alpha")),
    "hht_alpha": F("float", 0.0, 1.0 / 3.0),
    "rho_inf": F("float", 0.0, 1.0),
    "time_limit_s": F("float", 0.01, 600.0),
    "stop_speed_mps": F("float", 1.0e-4, 10.0),
    "log_interval_s": F("float", 1.0e-6, 1.0),
    "engaging_speed_mps": F("float", 1.0, 150.0),
    "sink_rate_mps": F("float", -10.0, 15.0),
    "pitch_deg": F("float", -30.0, 30.0),
    "roll_deg": F("float", -30.0, 30.0),
    "yaw_deg": F("float", -30.0, 30.0),
    "lateral_offset_m": F("float", -10.0, 10.0),
    "hook_height_m": F("float", 0.0, 10.0),
    "x_from_ramp_m": F("float", 0.0, 200.0),
    "throttle": F("float", 0.0, 1.2),
}


def _pos(hi: float = BIG, lo: float = 1.0e-12) -> Field:
    return F("float", lo, hi)


def _damper() -> dict:
    return {"preload_N": _pos(lo=0.0), "stiffness_N_m": _pos(lo=0.0), "stroke_m": _pos(100.0),
            "damping_N_s2_m2": _pos(lo=0.0), "return_ratio": F("float", 0.0, 1.0)}


ARRESTING_GEAR = {
    "schema": F("str", choices=("tailhook.arresting_gear/1",)),
    "pendant": {
        "sheave_span_m": _pos(200.0, 1.0), "terminal_gap_m": _pos(20.0, 0.01), "diameter_m": _pos(0.5),
        "axial_stiffness_N": _pos(),
        "linear_density_kg_m": _pos(1000.0), "terminal_mass_kg": _pos(1.0e4, 0.0), "height_m": _pos(1.0),
        "support_stiffness_N_m": _pos(), "support_friction": _pos(2.0, 0.0), "fine_element_m": _pos(10.0, 0.01),
        "fine_half_width_m": _pos(50.0, 0.1), "coarse_element_m": _pos(20.0, 0.01), "axial_damping_N_s": _pos(lo=0.0),
    },
    "purchase_cable": {
        "axial_stiffness_N": _pos(), "linear_density_kg_m": _pos(1000.0), "below_deck_length_m": _pos(2000.0, 1.0),
        "segments": F("int", 1, 500), "axial_damping_N_s": _pos(lo=0.0),
    },
    "sheave_damper": _damper(),
    "anchor_damper": _damper(),
    "engine": {
        "reeving_ratio": _pos(100.0, 1.0), "ram_area_m2": _pos(10.0), "effective_mass_kg": _pos(1.0e6),
        "fluid_density_kg_m3": _pos(1.0e4, 100.0), "discharge_coefficient": _pos(1.0, 0.05),
        "accumulator_pressure_Pa": _pos(1.0e9, 0.0), "accumulator_gas_volume_m3": _pos(100.0),
        "accumulator_exponent": F("float", 1.0, 2.0), "design_runout_m": _pos(500.0, 1.0),
        "design_speed_mps": _pos(150.0, 1.0), "design_thrust_N": _pos(1.0e7, 0.0), "energy_margin": F("float", 1.0, 3.0), "terminal_speed_ratio": F("float", 0.0, 1.0),
        "valve_closing_m": _pos(100.0, 0.01), "weight_setting_kg": _pos(1.0e6, 100.0),
        "min_valve_area_m2": _pos(1.0),
    },
    "wires": {"count": F("int", 1, 8)},
}


def _gear() -> dict:
    return {
        "extended_length_m": _pos(10.0, 0.01), "stroke_m": _pos(5.0, 0.01), "gas_pressure_Pa": _pos(1.0e9),
        "gas_area_m2": _pos(1.0), "gas_volume_m3": _pos(10.0), "gas_exponent": F("float", 1.0, 1.67),
        "oil_stroke_m": F("floats", 0.0, 10.0, min_length=2, increasing=True),
        "oil_coefficient_N_s2_m2": F("floats", 0.0, 1.0e9, min_length=2),
        "rebound_ratio": _pos(1000.0, 0.0), "seal_friction_N": _pos(lo=0.0), "bearing_friction": _pos(1.0, 0.0),
        "unsprung_mass_kg": _pos(1.0e4, 0.1), "tire_radius_m": _pos(5.0, 0.01),
        "tire_deflection_m": F("floats", 0.0, 5.0, min_length=2, increasing=True),
        "tire_force_N": F("floats", 0.0, 1.0e9, min_length=2), "tire_damping_N_s_m": _pos(lo=0.0),
        "wheel_inertia_kg_m2": _pos(1.0e4), "friction": _pos(3.0, 0.0), "slip_velocity_mps": _pos(100.0),
    }


LANDING_GEAR = {
    "schema": F("str", choices=("tailhook.landing_gear/1",)),
    "main": _gear(),
    "nose": _gear(),
    "strut": {"lateral_stiffness_N_m": _pos(), "lateral_damping_N_s_m": _pos(lo=0.0), "stop_stiffness_N_m": _pos()},
}

HOOK = {
    "schema": F("str", choices=("tailhook.hook/1",)),
    "geometry": {
        "lug_half_width_m": _pos(5.0, 0.01), "y_frame_length_m": _pos(20.0, 0.01),
        "throat_from_point_m": _pos(2.0, 0.0), "y_frame_elements": F("int", 1, 50), "shank_elements": F("int", 1, 50),
    },
    "materials": {f"{part}_{q}": _pos(1.0e5, 0.001) for part in ("hook", "shank", "y_frame")
                  for q in ("density_kg_m3", "shear_GPa", "bulk_GPa")},
    "sections": {
        "y_frame_outer_m": _pos(1.0), "y_frame_wall_m": _pos(0.5), "shank_outer_m": _pos(1.0),
        "shank_wall_m": _pos(0.5), "hook_outer_m": _pos(1.0), "yoke_mass_kg": _pos(1.0e4),
    },
    "hold_down": {"preload_N_m": _pos(lo=0.0), "stiffness_N_m_rad": _pos(lo=0.0), "damping_N_m_s": _pos(lo=0.0),
                  "stop_stiffness_N_m_rad": _pos()},
    "centring": {"stiffness_N_m_rad": _pos(lo=0.0), "damping_N_m_s": _pos(lo=0.0), "limit_deg": _pos(90.0),
                 "stop_stiffness_N_m_rad": _pos()},
    "contact": {
        "deck_stiffness_N_m": _pos(), "deck_damping_N_s_m2": _pos(lo=0.0), "deck_friction": _pos(3.0, 0.0),
        "throat_radius_m": _pos(1.0), "cable_stiffness_N_m": _pos(), "cable_damping_N_s_m2": _pos(lo=0.0),
        "cable_friction": _pos(3.0, 0.0), "cable_slip_velocity_mps": _pos(10.0, 1e-4),
        "joint_stiffness_N_m": _pos(),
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


def _divisor() -> Field:
    return F("int", 1, 1_000_000)


# controls[index] -> command: [index, scale, offset]
_PX4_MAP = F("floats", -1.0e3, 1.0e3, length=3)
# [servo channel (1-based), pwm_lo, pwm_hi, command at pwm_lo, command at pwm_hi]
_AP_MAP = F("floats", -1.0e4, 1.0e4, length=5)

HIL = {
    "schema": F("str", choices=("tailhook.hil/1",)),
    "vehicle": F("str"),
    "rates": {"sensor_divisor": _divisor(), "gps_divisor": _divisor(), "state_divisor": _divisor(),
              "link_divisor": _divisor(), "timing_divisor": _divisor()},
    "scheduler": {
        "spin_us": F("float", 0.0, 1.0e5),
        "overrun_policy": F("str", choices=("continue", "halt")),
        "lockstep_timeout_s": F("float", 1.0e-3, 3600.0),
        "startup_timeout_s": F("float", 1.0e-3, 3600.0),
    },
    "failsafe": {
        "controls_max_age_s": F("float", 1.0e-3, 60.0),
        "on_stale": F("str", choices=("hold", "neutral")),
        "dump_frames": F("int", 1, 1_000_000),
    },
    "zenoh": {
        "mode": F("str", choices=("peer", "client")),
        "listen": F("strs"),
        "connect": F("strs"),
        "multicast_scouting": F("bool"),
        "config_file": F("str"),
    },
    "px4": {
        "host": F("str"), "port": F("int", 1, 65535), "signing_key_hex": F("str"),
        "system_id": F("int", 1, 255), "component_id": F("int", 0, 255),
        "elevator": _PX4_MAP, "aileron": _PX4_MAP, "rudder": _PX4_MAP, "flap": _PX4_MAP, "throttle": _PX4_MAP,
    },
    "ardupilot": {
        "host": F("str"), "port": F("int", 1, 65535),
        "elevator": _AP_MAP, "aileron": _AP_MAP, "rudder": _AP_MAP, "flap": _AP_MAP, "throttle": _AP_MAP,
    },
    "sensors": {
        "seed": F("int", 0, 2**63 - 1),
        "accel_noise_mps2": F("float", 0.0, 10.0),
        "gyro_noise_rps": F("float", 0.0, 1.0),
        "mag_noise_gauss": F("float", 0.0, 1.0),
        "baro_noise_hpa": F("float", 0.0, 10.0),
        "diff_pressure_noise_hpa": F("float", 0.0, 10.0),
        "gps_horizontal_noise_m": F("float", 0.0, 100.0),
        "gps_vertical_noise_m": F("float", 0.0, 100.0),
        "gps_velocity_noise_mps": F("float", 0.0, 10.0),
    },
    "pilot": {
        "mode": F("str", choices=("direct", "dlc")),
        "input": F("str", choices=("keyboard", "gamepad", "mavlink")),
        "input_divisor": _divisor(),
        "gamma_rate_dps": F("float", 0.1, 20.0),
        "waveoff_climb_deg": F("float", 0.0, 15.0),
        "path_pitch_gains": PID,
        "path_pitch_limit_deg": F("float", 0.0, 20.0),
        "alpha_throttle_gains": PID,
        "deadband": F("float", 0.0, 0.5),
        "keyboard_deflection": F("float", 0.05, 1.0),
        "throttle_step": F("float", 0.01, 0.5),
        "gamepad_axes": F("floats", 0.0, 31.0, length=3),
        "gamepad_throttle_axis": F("int", -1, 31),
        "gamepad_waveoff_button": F("int", 0, 31),
        "mavlink_host": F("str"),
        "mavlink_port": F("int", 1, 65535),
        "mavlink_waveoff_button": F("int", 0, 15),
    },
    "home": {
        "latitude_deg": F("float", -89.0, 89.0),
        "longitude_deg": F("float", -180.0, 180.0),
        "altitude_m": F("float", -500.0, 9000.0),
        "mag_field_ned_gauss": vec3(-1.0, 1.0),
    },
}
