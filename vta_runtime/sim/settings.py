"""Settings of the home simulation: one typed record with documented defaults."""
from __future__ import annotations

from dataclasses import dataclass, field

from ..messages.actions import ActionLimits
from .layout import PersonSpec


@dataclass
class SimSettings:
    """Everything tunable in `HomeSim`. Units: metres, seconds, radians unless named _deg."""

    mjcf_path: str = ""  # "" = the shipped assets/home.xml
    physics_dt: float = 0.002  # 500 Hz physics
    control_dt: float = 0.02  # 50 Hz control: one `step_control()` call
    sleep: bool = True  # let resting objects sleep (MuJoCo island sleeping): ~3x faster stepping
    # base limits (what the skills may command)
    max_speed: float = 0.7  # m/s translation
    max_accel: float = 1.0  # m/s^2 translation
    max_yaw_rate: float = 1.5  # rad/s
    max_yaw_accel: float = 4.0  # rad/s^2
    # safety
    robot_radius: float = 0.25  # base footprint (the collision cylinder)
    inflation_margin: float = 0.06  # extra clearance the planner keeps
    comfort_margin: float = 0.25  # beyond the inflation: cells closer than this cost extra
    lookahead_time_s: float = 0.3  # collision look-ahead beyond the stopping distance
    user_radius: float = 0.25
    # the longest move, the largest turn, the longest following: the one table the controller checks too
    limits: ActionLimits = field(default_factory=ActionLimits)
    # planning / control
    grid_resolution: float = 0.05
    pursuit_lookahead: float = 0.45
    position_tolerance: float = 0.05  # what navigate aims for (the contract is 0.3 m)
    yaw_tolerance_deg: float = 3.0
    stand_off: float = 0.06  # standing poses keep inflation + this from furniture
    follow_distance: float = 1.0
    give_distance: float = 0.8
    # perception (find, visible flags)
    hfov_deg: float = 100.0
    vfov_deg: float = 75.0
    feedback_period_s: float = 0.5
    # more names for the home's places, furniture and object kinds (alias -> canonical name, both as `names.norm`
    # writes them): a domain's synonyms (the humanoid actor passes its domain's on); tried before the body's own few
    aliases: dict[str, str] = field(default_factory=dict)
    # people besides the user: None = the layout's household (layout.PEOPLE); a scenario may place others
    people: tuple[PersonSpec, ...] | None = None
    person_radius: float = 0.25  # a person's footprint for planning and the collision stop
    person_speed: float = 0.5  # m/s, walking when followed or guided
    guide_distance: float = 1.0  # a guided person walks this far behind the robot
