"""A ROSCO-like baseline controller: the variable-speed torque law and the gain-scheduled collective pitch PI.

The law of NREL's ROSCO controller (Abbas, Zalkind, Pao, Wright 2022, "A reference open-source
controller for fixed and floating offshore wind turbines", Wind Energ. Sci. 7, 53-73; its source
``ControllerBlocks.f90``, ``Controllers.f90``, ``Filters.f90``), written anew as a sampled law with
its state in one immutable value. Names in capitals are ROSCO's (``DISCON.IN``). Each sample of
length dt, in ROSCO's order:

1. Filters. Generator speed: ``GenSpeedF`` = first-order low-pass at ``F_LPFCornerFreq``
   (``F_LPFType`` = 1) or second-order with ``F_LPFDamping`` (2). The pitch command for the gain
   schedule: ``PC_PitComTF`` = second-order low-pass (``F_LPFCornerFreq`` / 4, damping 0.7) of the
   last command. Wind: the estimate ``WE_Vw`` = low-pass at ``F_WECornerFreq`` of the hub-height
   wind speed (ROSCO's ``WE_Mode`` = 0), and ``WE_Vw_F`` the same filter once more.
2. Set points. Pitch: ``PC_RefSpd``, raised by the setpoint smoother's shift when it is negative.
   Torque: ``VS_RefSpd`` = low-pass at ``F_VSRefSpdCornerFreq`` of ``VS_TSRopt WE_Vw / R N``
   (``VS_ControlMode`` = 2, TSR tracking), of ``(P_e / VS_Rgn2K)^(1/3)`` (3) or the rated speed
   (1), clipped to [``VS_MinOMSpd``, rated ``VS_RefSpd``], lowered by a positive shift, and at
   least ``VS_MinOMSpd``.
3. State machine (``VS_ControlMode`` = 1 only): region 3 when the last pitch command is at least
   ``PC_MinPit + PC_Switch``; else 2.5 when the above-rated PI asks more than 1.01 ``VS_MaxOMTq``;
   else 2 above ``VS_MinOMSpd`` and below rated speed; else 1.5 below ``VS_MinOMSpd`` (ROSCO's
   error state 0, at or above rated speed without the 2.5 PI's call, holds the last torque).
4. Setpoint smoother (``SS_Mode`` = 1): the shift ``dOmega = PC_RefSpd ((theta - theta_min) / 0.524
   SS_VSGain - (VS_RtPwr - P_e) / VS_RtPwr SS_PCGain)``, low-passed at ``F_SSCornerFreq``:
   above rated it lowers the torque loop's set point (so the torque saturates at its rated
   value), below rated it raises the pitch loop's (so the pitch stays at its minimum).
5. Torque. TSR tracking: a PI (``VS_KP``, ``VS_KI``) on ``VS_RefSpd - GenSpeedF`` within
   [``VS_MinTq``, T_max]. k omega^2 (mode 1): region 2 ``VS_Rgn2K GenSpeedF^2``; region 1.5 a PI
   towards ``VS_MinOMSpd`` within [``VS_MinTq``, ``VS_Rgn2K VS_MinOMSpd^2``]; region 2.5 a PI
   towards the rated speed within [``VS_Rgn2K VS_RefSpd^2``, ``VS_ArSatTq``]; region 3 the rated
   torque ``VS_RtTq`` (``VS_ConstPower`` = 0) or the constant power ``VS_RtPwr / (VS_GenEff
   GenSpeedF)`` (1). T_max is ``min(VS_RtPwr / (VS_GenEff GenSpeedF), VS_MaxTq)`` for constant
   power, ``VS_RtTq`` for constant torque. Then clipped to [``VS_MinTq``, ``VS_MaxTq``] and rate
   limited to ``VS_MaxRat``.
6. Pitch. Gains ``PC_GS_KP``, ``PC_GS_KI`` interpolated at ``PC_PitComTF`` in ``PC_GS_angles``
   (held beyond the ends); a PI on ``PC_RefSpd - GenSpeedF`` within [theta_min, ``PC_MaxPit``];
   the minimum theta_min = max(``PS_BldPitchMin``(``WE_Vw_F``), ``PC_FinePit``) with peak shaving
   (``PS_Mode`` = 1), else ``PC_FinePit``; the command clipped to that range, rate limited to
   [``PC_MinRat``, ``PC_MaxRat``], and clipped to the hardware range [``PC_MinPit``, ``PC_MaxPit``].

Anti-windup as ROSCO writes it: every PI clamps its integrator to its output range
(:func:`~.blocks.pi_step`). ROSCO's gains are negative (a positive speed error lowers the torque
and the pitch).

Not implemented (the law refuses a file that turns them on): the wind-speed estimators
(``WE_Mode`` 1, 2: the immersion-and-invariance and extended-Kalman estimators need the rotor's
Cp table; the estimate here is the filtered hub-height wind, ``WE_Mode`` = 0), individual pitch,
tower damping, floating feedback, power-reference tracking, fixed-pitch modes, start-up and
shutdown, notch filters, open loop, ROSCO's own pitch-actuator filter (the actuator is the
model's component), derivative gains.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

import numpy as np

from ..errors import ParameterError
from ..io.discon import DisconEntry, read_discon
from .blocks import at_rest, clip, low_pass, low_pass2, pi_step, rate_limit

#: ROSCO flags of features this law does not implement; each must be 0 in the file.
OFF_FLAGS = ("IPC_ControlMode", "Y_ControlMode", "PRC_Mode", "TD_Mode", "Fl_Mode", "VS_FBP", "SU_Mode", "SD_Mode",
             "OL_Mode", "PA_Mode", "PF_Mode", "AWC_Mode", "Flp_Mode", "TRA_Mode", "F_NumNotchFilts")
#: Setpoint smoother: the pitch span that counts as full shift (rad), ROSCO's constant.
SS_PITCH_SPAN = 0.524
#: Gain-schedule pitch filter: corner (times F_LPFCornerFreq) and damping, ROSCO's constants.
SCHEDULE_FILTER = (0.25, 0.7)


@dataclass(frozen=True)
class RoscoParams:
    """The parameters of the law (module docstring), SI and radians; field names are ROSCO's in lower case.

    Efficiencies are fractions (``vs_gen_eff`` = ``VS_GenEff`` / 100). ``vs_kp``, ``vs_ki`` are the
    first entries of ROSCO's ``VS_KP``, ``VS_KI``. ``off_flags`` holds the file's values of
    :data:`OFF_FLAGS`.
    """

    f_lpf_type: int
    f_lpf_corner_freq: float
    f_lpf_damping: float
    f_ss_corner_freq: float
    f_we_corner_freq: float
    f_vs_ref_spd_corner_freq: float
    vs_control_mode: int
    vs_const_power: int
    pc_control_mode: int
    ss_mode: int
    ps_mode: int
    we_mode: int
    pc_gs_angles: tuple[float, ...]
    pc_gs_kp: tuple[float, ...]
    pc_gs_ki: tuple[float, ...]
    pc_max_pit: float
    pc_min_pit: float
    pc_max_rat: float
    pc_min_rat: float
    pc_ref_spd: float
    pc_fine_pit: float
    pc_switch: float
    vs_gen_eff: float
    vs_ar_sat_tq: float
    vs_max_rat: float
    vs_max_tq: float
    vs_min_tq: float
    vs_min_om_spd: float
    vs_rgn2k: float
    vs_rt_pwr: float
    vs_rt_tq: float
    vs_ref_spd: float
    vs_kp: float
    vs_ki: float
    vs_tsr_opt: float
    ss_vs_gain: float
    ss_pc_gain: float
    ps_wind_speeds: tuple[float, ...]
    ps_bld_pitch_min: tuple[float, ...]
    we_blade_radius: float
    we_gearbox_ratio: float
    we_rho_air: float
    off_flags: tuple[tuple[str, int], ...] = field(default=())

    def __post_init__(self) -> None:
        n = len(self.pc_gs_angles)
        if n == 0 or len(self.pc_gs_kp) != n or len(self.pc_gs_ki) != n:
            raise ParameterError(f"RoscoParams: PC_GS_angles, PC_GS_KP and PC_GS_KI must have one equal, non-zero length, "
                                 f"got {n}, {len(self.pc_gs_kp)}, {len(self.pc_gs_ki)}")
        if np.any(np.diff(self.pc_gs_angles) <= 0) or np.any(np.diff(self.ps_wind_speeds) <= 0):
            raise ParameterError("RoscoParams: PC_GS_angles and PS_WindSpeeds must be strictly increasing")
        if len(self.ps_wind_speeds) != len(self.ps_bld_pitch_min):
            raise ParameterError(f"RoscoParams: PS_WindSpeeds has {len(self.ps_wind_speeds)} entries, "
                                 f"PS_BldPitchMin {len(self.ps_bld_pitch_min)}; they must match")
        positive = ("f_lpf_corner_freq", "f_ss_corner_freq", "f_we_corner_freq", "f_vs_ref_spd_corner_freq", "vs_gen_eff",
                    "vs_max_rat", "vs_max_tq", "vs_min_om_spd", "vs_rt_pwr", "vs_rt_tq", "vs_ref_spd", "pc_ref_spd",
                    "pc_max_rat", "vs_tsr_opt", "we_blade_radius", "we_gearbox_ratio", "we_rho_air")
        for name in positive:
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ParameterError(f"RoscoParams: {name.upper()} must be positive and finite, got {v!r}")
        if not self.pc_min_pit < self.pc_max_pit or not self.pc_min_rat < self.pc_max_rat:
            raise ParameterError(f"RoscoParams: expected PC_MinPit < PC_MaxPit and PC_MinRat < PC_MaxRat, got "
                                 f"{self.pc_min_pit}, {self.pc_max_pit}, {self.pc_min_rat}, {self.pc_max_rat}")

    @property
    def vs_min_om_tq(self) -> float:
        """``VS_MinOMTq`` = ``VS_Rgn2K VS_MinOMSpd^2`` (N m), the region 1.5 torque ceiling."""
        return self.vs_rgn2k * self.vs_min_om_spd**2

    @property
    def vs_max_om_tq(self) -> float:
        """``VS_MaxOMTq`` = ``VS_Rgn2K VS_RefSpd^2`` (N m), the region 2.5 torque floor."""
        return self.vs_rgn2k * self.vs_ref_spd**2


# DISCON name, kind: "i" integer, "f" first number, "a" all numbers, "%" percent -> fraction
_KEYS: dict[str, tuple[str, str]] = {
    "f_lpf_type": ("F_LPFType", "i"), "f_lpf_corner_freq": ("F_LPFCornerFreq", "f"),
    "f_lpf_damping": ("F_LPFDamping", "f"), "f_ss_corner_freq": ("F_SSCornerFreq", "f"),
    "f_we_corner_freq": ("F_WECornerFreq", "f"), "f_vs_ref_spd_corner_freq": ("F_VSRefSpdCornerFreq", "f"),
    "vs_control_mode": ("VS_ControlMode", "i"), "vs_const_power": ("VS_ConstPower", "i"),
    "pc_control_mode": ("PC_ControlMode", "i"), "ss_mode": ("SS_Mode", "i"), "ps_mode": ("PS_Mode", "i"),
    "we_mode": ("WE_Mode", "i"), "pc_gs_angles": ("PC_GS_angles", "a"), "pc_gs_kp": ("PC_GS_KP", "a"),
    "pc_gs_ki": ("PC_GS_KI", "a"), "pc_max_pit": ("PC_MaxPit", "f"), "pc_min_pit": ("PC_MinPit", "f"),
    "pc_max_rat": ("PC_MaxRat", "f"), "pc_min_rat": ("PC_MinRat", "f"), "pc_ref_spd": ("PC_RefSpd", "f"),
    "pc_fine_pit": ("PC_FinePit", "f"), "pc_switch": ("PC_Switch", "f"), "vs_gen_eff": ("VS_GenEff", "%"),
    "vs_ar_sat_tq": ("VS_ArSatTq", "f"), "vs_max_rat": ("VS_MaxRat", "f"), "vs_max_tq": ("VS_MaxTq", "f"),
    "vs_min_tq": ("VS_MinTq", "f"), "vs_min_om_spd": ("VS_MinOMSpd", "f"), "vs_rgn2k": ("VS_Rgn2K", "f"),
    "vs_rt_pwr": ("VS_RtPwr", "f"), "vs_rt_tq": ("VS_RtTq", "f"), "vs_ref_spd": ("VS_RefSpd", "f"),
    "vs_kp": ("VS_KP", "f"), "vs_ki": ("VS_KI", "f"), "vs_tsr_opt": ("VS_TSRopt", "f"),
    "ss_vs_gain": ("SS_VSGain", "f"), "ss_pc_gain": ("SS_PCGain", "f"), "ps_wind_speeds": ("PS_WindSpeeds", "a"),
    "ps_bld_pitch_min": ("PS_BldPitchMin", "a"), "we_blade_radius": ("WE_BladeRadius", "f"),
    "we_gearbox_ratio": ("WE_GearboxRatio", "f"), "we_rho_air": ("WE_RhoAir", "f"),
}


def _numbers(entry: DisconEntry) -> tuple[float, ...] | None:
    """The entry's value as a tuple of numbers; None for text."""
    value = entry.value
    if isinstance(value, str):
        return None
    return value if isinstance(value, tuple) else (value,)


def _convert(raw: dict[str, DisconEntry], key: str, kind: str, path: Path) -> object:
    value = _numbers(raw[key])
    if not value:
        raise ParameterError(f"{path}: {key} = {raw[key].value!r}; expected a number")
    if kind == "a":
        return tuple(value)
    if kind == "i":
        return int(value[0])
    return value[0] / 100.0 if kind == "%" else value[0]


def rosco_params_from_discon(path: str | Path) -> RoscoParams:
    """The :class:`RoscoParams` of a ROSCO ``DISCON.IN`` (read by :func:`wecs_ocp.io.discon.read_discon`).

    Raises
    ------
    ParameterError
        The file cannot be read, a parameter the law needs is missing or not a number, or the
        values are inconsistent (:class:`RoscoParams`).
    """
    path = Path(path)
    raw = read_discon(path)
    missing = [key for key, _ in _KEYS.values() if key not in raw]
    if missing:
        raise ParameterError(f"{path}: the ROSCO parameter(s) {', '.join(missing)} are missing; the law needs them "
                             "(a DISCON.IN written by ROSCO 2.x has them all)")
    values = {name: _convert(raw, key, kind, path) for name, (key, kind) in _KEYS.items()}
    off = tuple((k, int(v[0])) for k in OFF_FLAGS if k in raw and (v := _numbers(raw[k])))
    return RoscoParams(**values, off_flags=off)  # type: ignore[arg-type]


def check_supported(p: RoscoParams) -> None:
    """Raise :class:`ParameterError` if ``p`` asks for a mode this law does not implement (module docstring)."""
    on = [f"{k} = {v}" for k, v in p.off_flags if v != 0]
    if on:
        raise ParameterError(f"ROSCO law: {', '.join(on)} is not implemented; set it to 0 in the DISCON file")
    choices = (("VS_ControlMode", p.vs_control_mode, (1, 2, 3)), ("F_LPFType", p.f_lpf_type, (1, 2)),
               ("PC_ControlMode", p.pc_control_mode, (1,)), ("VS_ConstPower", p.vs_const_power, (0, 1)),
               ("SS_Mode", p.ss_mode, (0, 1)), ("PS_Mode", p.ps_mode, (0, 1)))
    for name, value, allowed in choices:
        if value not in allowed:
            raise ParameterError(f"ROSCO law: {name} = {value} is not implemented; expected one of {allowed}")
    if p.we_mode != 0:
        raise ParameterError(f"ROSCO law: WE_Mode = {p.we_mode} (an estimator on the rotor's Cp table) is not implemented; "
                             "use the filtered hub-height wind, dataclasses.replace(params, we_mode=0)")


@dataclass(frozen=True)
class RoscoMeasurement:
    """What the law reads each sample: ``generator_speed`` (rad/s), ``pitch`` (rad, collective),
    ``wind_speed`` (m/s, hub height), ``electrical_power`` (W), ``generator_torque`` (N m)."""

    generator_speed: float
    pitch: float
    wind_speed: float
    electrical_power: float
    generator_torque: float


@dataclass(frozen=True)
class RoscoCommand:
    """What the law commands: ``generator_torque`` (N m, HSS) and ``pitch`` (rad, collective)."""

    generator_torque: float
    pitch: float


@dataclass(frozen=True)
class RoscoState:
    """The law's memory. Filters: ``speed_f`` (generator speed), ``schedule_f`` (pitch for the gains),
    ``wind_f``, ``wind_ff`` (the estimate and its filtered value), ``vs_ref_f``, ``ss_f`` (the
    setpoint shift). Their outputs: ``gen_speed_f``, ``pitch_tf`` (rad), ``we_vw``, ``we_vw_f`` (m/s),
    ``ss_del_omega_f`` (rad/s). Integrators ``i_pc`` (rad), ``i_vs``, ``i_ar``, ``i_br`` (N m); PI outputs
    ``gen_ar_tq``, ``gen_br_tq`` (N m); last commands ``torque``, ``pitch`` (after the rate limits),
    ``pc_min_pit`` (rad, the last pitch minimum), ``power`` (W, last measured), ``vs_state``
    (ROSCO's VS_State: 1 region 1.5, 2 region 2, 3 region 2.5, 4 constant torque, 5 constant power)."""

    speed_f: tuple[float, ...]
    schedule_f: tuple[float, ...]
    wind_f: tuple[float, ...]
    wind_ff: tuple[float, ...]
    vs_ref_f: tuple[float, ...]
    ss_f: tuple[float, ...]
    gen_speed_f: float
    pitch_tf: float
    we_vw: float
    we_vw_f: float
    ss_del_omega_f: float
    i_pc: float
    i_vs: float
    i_ar: float
    i_br: float
    gen_ar_tq: float
    gen_br_tq: float
    torque: float
    pitch: float
    pc_min_pit: float
    power: float
    vs_state: int

    @property
    def command(self) -> RoscoCommand:
        """The commands this state holds (the last sample's)."""
        return RoscoCommand(self.torque, self.pitch)


def _tsr_speed(p: RoscoParams, wind: float, power: float) -> float:
    """The torque loop's unfiltered speed reference ``VS_RefSpd_TSR`` (rad/s)."""
    if p.vs_control_mode == 2:
        return p.vs_tsr_opt * wind / p.we_blade_radius * p.we_gearbox_ratio
    if p.vs_control_mode == 3:
        return (max(power, 0.0) / p.vs_rgn2k) ** (1.0 / 3.0)
    return p.vs_ref_spd


def _shift(p: RoscoParams, pitch: float, pitch_min: float, power: float) -> float:
    """The setpoint smoother's unfiltered shift ``DelOmega`` (rad/s); 0 with ``SS_Mode`` = 0."""
    if p.ss_mode == 0:
        return 0.0
    return p.pc_ref_spd * ((pitch - pitch_min) / SS_PITCH_SPAN * p.ss_vs_gain
                           - (p.vs_rt_pwr - power) / p.vs_rt_pwr * p.ss_pc_gain)


def minimum_pitch(p: RoscoParams, wind: float | np.ndarray) -> float | np.ndarray:
    """The pitch controller's minimum (rad) at the estimated ``wind`` (m/s, a number or an array):
    ``PC_FinePit``, raised by peak shaving with ``PS_Mode`` = 1 (``PS_BldPitchMin`` over
    ``PS_WindSpeeds``, interpolated, held beyond the table's ends)."""
    if p.ps_mode == 0:
        return np.full(np.shape(wind), p.pc_fine_pit) if np.ndim(wind) else p.pc_fine_pit
    floor = np.maximum(np.interp(wind, p.ps_wind_speeds, p.ps_bld_pitch_min), p.pc_fine_pit)
    return floor if np.ndim(wind) else float(floor)


def rosco_initial_state(p: RoscoParams, m: RoscoMeasurement) -> RoscoState:
    """The state after ROSCO's first call: filters at rest at the measurements, the pitch PI at
    the measured pitch, the torque PI at the measured torque, the region from the pitch.

    Raises
    ------
    ParameterError
        ``p`` asks for a mode the law does not implement (:func:`check_supported`).
    """
    check_supported(p)
    order = p.f_lpf_type
    vs_ref = clip(_tsr_speed(p, m.wind_speed, m.electrical_power), p.vs_min_om_spd, p.vs_ref_spd)
    pc_min = minimum_pitch(p, m.wind_speed)
    ss = _shift(p, m.pitch, pc_min, m.electrical_power)
    region3 = m.pitch >= pc_min + p.pc_switch
    return RoscoState(
        speed_f=at_rest(m.generator_speed, order), schedule_f=at_rest(m.pitch, 2), wind_f=at_rest(m.wind_speed, 1),
        wind_ff=at_rest(m.wind_speed, 1), vs_ref_f=at_rest(vs_ref, 1), ss_f=at_rest(ss, 1),
        gen_speed_f=m.generator_speed, pitch_tf=m.pitch, we_vw=m.wind_speed, we_vw_f=m.wind_speed, ss_del_omega_f=ss,
        i_pc=m.pitch, i_vs=m.generator_torque, i_ar=p.vs_max_om_tq, i_br=p.vs_min_om_tq, gen_ar_tq=p.vs_max_om_tq,
        gen_br_tq=p.vs_min_om_tq, torque=m.generator_torque, pitch=m.pitch, pc_min_pit=pc_min,
        power=m.electrical_power, vs_state=(5 if p.vs_const_power else 4) if region3 else 2,
    )


def _filters(p: RoscoParams, s: RoscoState, m: RoscoMeasurement, dt: float) -> RoscoState:
    """Step 1 of the module docstring (the wind filters use the estimate of the last sample, as ROSCO)."""
    speed_mem: tuple[float, ...]
    if p.f_lpf_type == 1:
        speed, speed_mem = low_pass(m.generator_speed, s.speed_f, p.f_lpf_corner_freq, dt)
    else:
        speed, speed_mem = low_pass2(m.generator_speed, s.speed_f, p.f_lpf_corner_freq, p.f_lpf_damping, dt)
    k, zeta = SCHEDULE_FILTER
    pitch_tf, sched_mem = low_pass2(s.pitch, s.schedule_f, k * p.f_lpf_corner_freq, zeta, dt)
    we_vw_f, wind_ff = low_pass(s.we_vw, s.wind_ff, p.f_we_corner_freq, dt)
    we_vw, wind_f = low_pass(m.wind_speed, s.wind_f, p.f_we_corner_freq, dt)
    return replace(s, speed_f=speed_mem, gen_speed_f=speed, schedule_f=sched_mem, pitch_tf=pitch_tf,
                   wind_ff=wind_ff, we_vw_f=we_vw_f, wind_f=wind_f, we_vw=we_vw)


def _region(p: RoscoParams, s: RoscoState) -> int:
    """ROSCO's VS_State (step 3), from the last sample's pitch command and PI outputs."""
    if s.pitch >= s.pc_min_pit + p.pc_switch:
        return 5 if p.vs_const_power else 4
    if s.gen_ar_tq >= 1.01 * p.vs_max_om_tq:
        return 3
    if s.gen_br_tq >= p.vs_min_om_tq:
        return 2 if s.gen_speed_f < p.vs_ref_spd else 0
    return 1


def _torque(p: RoscoParams, s: RoscoState, vs_ref: float, dt: float) -> RoscoState:
    """Step 5 of the module docstring."""
    w = s.gen_speed_f
    # the constant-power torque; at a standstill it is unbounded and VS_MaxTq limits it
    const_power = p.vs_rt_pwr / p.vs_gen_eff / w if w > 0 else math.inf
    t_max = min(const_power, p.vs_max_tq) if p.vs_const_power else p.vs_rt_tq
    s_new = s
    if p.vs_control_mode in (2, 3):
        torque, i_vs = pi_step(vs_ref - w, s.i_vs, p.vs_kp, p.vs_ki, p.vs_min_tq, t_max, dt)
        s_new = replace(s, i_vs=i_vs)
    else:
        ar, i_ar = pi_step(vs_ref - w, s.i_ar, p.vs_kp, p.vs_ki, p.vs_max_om_tq, p.vs_ar_sat_tq, dt)
        br, i_br = pi_step(p.vs_min_om_spd - w, s.i_br, p.vs_kp, p.vs_ki, p.vs_min_tq, p.vs_min_om_tq, dt)
        state = _region(p, s)
        by_state = {1: br, 2: p.vs_rgn2k * w * w, 3: ar, 4: p.vs_rt_tq, 5: const_power}
        torque = by_state.get(state, s.torque)
        s_new = replace(s, i_ar=i_ar, i_br=i_br, gen_ar_tq=ar, gen_br_tq=br, vs_state=state)
    torque = clip(torque, p.vs_min_tq, min(p.vs_max_tq, t_max))
    return replace(s_new, torque=rate_limit(torque, s.torque, -p.vs_max_rat, p.vs_max_rat, dt))


def _pitch(p: RoscoParams, s: RoscoState, pc_ref: float, dt: float) -> RoscoState:
    """Step 6 of the module docstring."""
    kp = float(np.interp(s.pitch_tf, p.pc_gs_angles, p.pc_gs_kp))
    ki = float(np.interp(s.pitch_tf, p.pc_gs_angles, p.pc_gs_ki))
    command, i_pc = pi_step(pc_ref - s.gen_speed_f, s.i_pc, kp, ki, s.pc_min_pit, p.pc_max_pit, dt)
    pc_min = minimum_pitch(p, s.we_vw_f)
    command = rate_limit(clip(command, pc_min, p.pc_max_pit), s.pitch, p.pc_min_rat, p.pc_max_rat, dt)
    return replace(s, i_pc=i_pc, pc_min_pit=pc_min, pitch=clip(command, p.pc_min_pit, p.pc_max_pit))


def rosco_step(p: RoscoParams, s: RoscoState, m: RoscoMeasurement, dt: float) -> RoscoState:
    """One sample of the law (module docstring): the new state; its :attr:`RoscoState.command` is the output.

    Parameters
    ----------
    p : RoscoParams
    s : RoscoState
        The state after the last sample (:func:`rosco_initial_state` for the first).
    m : RoscoMeasurement
        This sample's measurements.
    dt : float (s)
        Sample time.
    """
    s = _filters(p, s, m, dt)
    shift = s.ss_del_omega_f
    pc_ref = p.pc_ref_spd - shift if shift < 0 else p.pc_ref_spd
    vs_ref_f, vs_mem = low_pass(_tsr_speed(p, s.we_vw, m.electrical_power), s.vs_ref_f, p.f_vs_ref_spd_corner_freq, dt)
    vs_ref = clip(vs_ref_f, p.vs_min_om_spd, p.vs_ref_spd)
    vs_ref = max(vs_ref - shift if shift > 0 else vs_ref, p.vs_min_om_spd)
    ss_f, ss_mem = low_pass(_shift(p, s.pitch, s.pc_min_pit, s.power), s.ss_f, p.f_ss_corner_freq, dt)
    s = replace(s, vs_ref_f=vs_mem, ss_f=ss_mem, ss_del_omega_f=ss_f)
    s = _torque(p, s, vs_ref, dt)
    return replace(_pitch(p, s, pc_ref, dt), power=m.electrical_power)


class RoscoController:
    """The law as a :class:`~wecs_ocp.simulate.SampledController` (the one stateful wrapper).

    Parameters
    ----------
    params : RoscoParams
    sample_time : float (s)
    inputs : (str, str)
        The DAE inputs it sets: the generator torque command and the collective pitch reference.
    measured : (str, str, str, str, str)
        The DAE outputs it reads, in :class:`RoscoMeasurement`'s order (generator speed, pitch,
        hub wind speed, electrical power, generator torque).
    initial : RoscoMeasurement
        The measurements at the start (ROSCO's first call).

    Raises
    ------
    ParameterError
        A non-positive sample time, the wrong number of names, or an unsupported mode.
    """

    def __init__(self, params: RoscoParams, *, sample_time: float, inputs: tuple[str, str],
                 measured: tuple[str, str, str, str, str], initial: RoscoMeasurement) -> None:
        if not (math.isfinite(sample_time) and sample_time > 0):
            raise ParameterError(f"RoscoController: sample_time must be positive, got {sample_time!r}")
        if len(inputs) != 2 or len(measured) != len(fields(RoscoMeasurement)):
            raise ParameterError(f"RoscoController: expected 2 input names and {len(fields(RoscoMeasurement))} measured "
                                 f"names, got {len(inputs)} and {len(measured)}")
        self.params, self.sample_time = params, float(sample_time)
        self.inputs, self.measured = tuple(inputs), tuple(measured)
        self.state = rosco_initial_state(params, initial)

    def initial(self) -> np.ndarray:
        """The commands before the first sample: the initial torque and pitch."""
        return np.array([self.state.torque, self.state.pitch])

    def step(self, t: float, measured: np.ndarray) -> np.ndarray:
        """The commands (torque, pitch) over [t, t + sample_time] from the measurements at t."""
        self.state = rosco_step(self.params, self.state, RoscoMeasurement(*(float(v) for v in measured)), self.sample_time)
        return np.array([self.state.torque, self.state.pitch])
