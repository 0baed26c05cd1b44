"""The simulated user: a torso and an articulated right arm (Sections V-A, V-B).

The paper's four participants (healthy adults aged 23-32) wore elbow and
shoulder braces to simulate movement limitations of the right arm. Here each
participant is a :class:`BodySize` built from anthropometric tables, each brace
a :class:`JointRanges`, and each of the paper's scenarios a :class:`Scenario`:
a body, a set of joint ranges, a place in front of the robot and the posture
the arm is held in when dressing starts.

Pieces, top to bottom:

* anthropometry (:class:`BodySize`, :data:`USERS`), joint ranges
  (:data:`CONDITIONS`), strength (:class:`Strength`), where the user sits
  (:class:`Placement`) and the scenarios (:data:`SCENARIOS`);
* the arm's forward kinematics in numpy (:func:`arm_points`,
  :func:`arm_postures`), which the pybullet body reproduces exactly;
* joint-space motion: minimum-jerk :class:`JointTrajectory`, seeded random
  motion for recording (:func:`random_motion`) and named sudden moves
  (:func:`perturbation`);
* the depth camera's skeleton read-out (:func:`skeleton_readout`,
  :class:`SkeletonCamera`);
* the pybullet body (:class:`SimulatedUser`): a static torso and a right arm
  driven by force-limited joint motors, so it pushes on what it meets and can
  be resisted;
* whether Baxter can follow the dressing path hand → elbow → shoulder at a
  fixed gripper orientation within its joint limits (:func:`dressing_path`,
  :func:`follow_path`), which is how the default :class:`Placement` and the
  rest postures were chosen.

Frames and units: every position is in Baxter's base frame (the world frame),
SI units (m, s, rad, N, N·m). Postures are ``[hand, elbow, shoulder]``, each
xyz, shape (9,). The arm's joint vector ``q`` is, in :data:`ARM_JOINT_NAMES`
order, the shoulder's plane of elevation, elevation and axial rotation
(the ISB Y-X-Y sequence of Wu et al. 2005, J Biomech 38:981-992) and the elbow
flexion, shape (4,), rad:

* plane of elevation φ: 0 raises the arm sideways (abduction, coronal plane),
  π/2 forwards (flexion, sagittal plane), more crosses the body;
* elevation θ: the angle between the upper arm and the downward vertical;
* axial rotation ψ: about the upper arm, positive internal;
* elbow flexion ε: 0 straight.

The forearm's pronation/supination and the wrist are not modelled: the hand is
a rigid extension of the forearm, and they do not move the hand, elbow or
shoulder points of eq 5.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace

import numpy as np
import pybullet as pb
from scipy.optimize import least_squares
from scipy.signal import lfilter

from dressing.sim.baxter import NEUTRAL_POSTURE, Baxter, quat_to_matrix, quat_z_to
from dressing.sim.scene import Scene

ARM_JOINT_NAMES = ("shoulder_plane", "shoulder_elevation", "shoulder_rotation", "elbow_flexion")
"""The simulated arm's joints, in the order of the joint vector ``q`` (4,)."""

SEGMENTS = ("upper_arm", "forearm", "hand")
"""The arm's rigid segments, in the order of their pybullet links."""

# ------------------------------------------------------------- anthropometry
WINTER_LENGTH_RATIOS = {"upper_arm": 0.186, "forearm": 0.146, "hand": 0.108, "shoulder_width": 0.259,
                        "thigh": 0.245}
"""Segment lengths as fractions of body height H (Winter, *Biomechanics and Motor
Control of Human Movement*, 4th ed. 2009, Fig. 4.1, after Drillis & Contini 1966):
shoulder-elbow 0.186 H, elbow-wrist 0.146 H, wrist-fingertip 0.108 H, shoulder
width 0.259 H, hip-knee 0.245 H."""

SITTING_ACROMION_RATIO = 0.34
"""Acromion height above the seat, sitting upright, as a fraction of stature:
about 0.34 H (US Army ANSUR 1988 survey means: about 0.60 m for men of 1.76 m,
0.56 m for women of 1.63 m)."""

WINTER_SEGMENT_INERTIA = {
    "upper_arm": (0.028, 0.436, 0.322),
    "forearm": (0.016, 0.430, 0.303),
    "hand": (0.006, 0.506, 0.297),
}
"""Per segment: mass as a fraction of body mass, centre of mass from the proximal
joint and radius of gyration about it, as fractions of segment length (Winter
2009, Table 4.1, after Dempster 1955)."""


@dataclass(frozen=True)
class BodySize:
    """Body dimensions of one simulated user.

    Build one with :meth:`from_stature`; lengths follow Winter's segment ratios
    (:data:`WINTER_LENGTH_RATIOS`), masses and inertias Dempster's
    (:data:`WINTER_SEGMENT_INERTIA`).

    Attributes
    ----------
    height : float
        Stature, m.
    mass : float
        Body mass, kg.
    upper_arm_length : float
        Shoulder joint centre to elbow joint centre, m.
    forearm_length : float
        Elbow to wrist, m.
    hand_length : float
        Wrist to the tip of the middle finger, m.
    upper_arm_radius, forearm_radius, hand_radius : float
        Radii of the capsules standing for the segments, m.
    shoulder_height : float
        Height of the shoulder joint centre above the seat, sitting upright, m.
    shoulder_offset : float
        Lateral distance from the body's midline to the shoulder joint centre, m.
    """

    height: float
    mass: float
    upper_arm_length: float
    forearm_length: float
    hand_length: float
    upper_arm_radius: float
    forearm_radius: float
    hand_radius: float
    shoulder_height: float
    shoulder_offset: float

    @classmethod
    def from_stature(cls, height: float, mass: float, upper_arm_radius: float, forearm_radius: float,
                     hand_radius: float) -> BodySize:
        """Dimensions from stature with Winter's ratios.

        The shoulder joint centre sits half of Winter's shoulder width
        (0.259 H) from the midline less 4 cm, and 3 cm below the acromion
        (:data:`SITTING_ACROMION_RATIO`): our estimates of where the centre of
        the humeral head lies under the acromion's lateral edge.

        Parameters
        ----------
        height : float
            Stature, m.
        mass : float
            Body mass, kg.
        upper_arm_radius, forearm_radius, hand_radius : float
            Capsule radii, m.
        """
        r = WINTER_LENGTH_RATIOS
        return cls(height=height, mass=mass, upper_arm_length=r["upper_arm"] * height,
                   forearm_length=r["forearm"] * height, hand_length=r["hand"] * height,
                   upper_arm_radius=upper_arm_radius, forearm_radius=forearm_radius, hand_radius=hand_radius,
                   shoulder_height=SITTING_ACROMION_RATIO * height - 0.03,
                   shoulder_offset=0.5 * r["shoulder_width"] * height - 0.04)

    @property
    def arm_radius(self) -> float:
        """The arm's radius d_r of eq 8: the thickest segment's, m."""
        return max(self.upper_arm_radius, self.forearm_radius)

    @property
    def segment_lengths(self) -> np.ndarray:
        """Upper arm, forearm and hand lengths, m, shape (3,)."""
        return np.array([self.upper_arm_length, self.forearm_length, self.hand_length])

    @property
    def segment_radii(self) -> np.ndarray:
        """Upper arm, forearm and hand capsule radii, m, shape (3,)."""
        return np.array([self.upper_arm_radius, self.forearm_radius, self.hand_radius])

    @property
    def segment_masses(self) -> np.ndarray:
        """Upper arm, forearm and hand masses, kg, shape (3,) (Dempster's fractions)."""
        return self.mass * np.array([WINTER_SEGMENT_INERTIA[s][0] for s in SEGMENTS])

    @property
    def torso_half_width(self) -> float:
        """Half-width of the torso box, m: the hanging upper arm just clears it."""
        return self.shoulder_offset - self.upper_arm_radius - 0.005

    @property
    def torso_half_depth(self) -> float:
        """Half the chest depth, m (0.07 H: 0.12 m for 1.75 m, ANSUR II's order)."""
        return 0.07 * self.height

    @property
    def thigh_radius(self) -> float:
        """Radius of the thigh capsules, m (0.043 H: 0.075 m for 1.75 m)."""
        return 0.043 * self.height


USERS = {
    "user1": BodySize.from_stature(1.75, 72.0, 0.050, 0.042, 0.030),
    "user2": BodySize.from_stature(1.63, 58.0, 0.045, 0.038, 0.027),
    "user3": BodySize.from_stature(1.83, 84.0, 0.054, 0.045, 0.032),
    "user4": BodySize.from_stature(1.69, 64.0, 0.047, 0.040, 0.028),
}
"""The four simulated participants (the paper's were healthy adults aged 23-32,
whose sizes it does not give; ours, chosen to span the adult range).

Statures and masses: user1 1.75 m / 72 kg and user3 1.83 m / 84 kg near the
50th and 85th percentiles of men, user2 1.63 m / 58 kg near the 50th percentile
of women, user4 1.69 m / 64 kg between (ANSUR II, Gordon et al. 2014, means
1.756 m for men and 1.629 m for women). Lengths from stature by Winter's ratios
(:data:`WINTER_LENGTH_RATIOS`); user1's upper arm is 0.33 m, forearm 0.26 m,
hand 0.19 m, shoulder 1.43 m above the floor. Radii r = C/2π from mid-upper-arm
circumferences of 28-34 cm and forearm circumferences of 24-28 cm (the range
of adult means in ANSUR II and NHANES); the hand's radius is about a third of
the hand breadth (8-9 cm)."""

# ------------------------------------------------------------- joint ranges
DEG = math.pi / 180.0


@dataclass(frozen=True)
class JointRanges:
    """Allowed joint angles of the arm, rad, in :data:`ARM_JOINT_NAMES` order.

    Attributes
    ----------
    lower, upper : tuple of 4 floats
        Bounds, rad; ``lower < upper`` for every joint.
    """

    lower: tuple[float, float, float, float]
    upper: tuple[float, float, float, float]

    def __post_init__(self):
        lo, hi = np.asarray(self.lower, float), np.asarray(self.upper, float)
        if lo.shape != (4,) or hi.shape != (4,):
            raise ValueError(f"joint ranges need 4 lower and 4 upper bounds, got {lo.shape} and {hi.shape}")
        if not np.all(lo < hi):
            raise ValueError(f"every lower bound must be below its upper bound: {lo} vs {hi}")
        object.__setattr__(self, "lower", tuple(float(v) for v in lo))
        object.__setattr__(self, "upper", tuple(float(v) for v in hi))

    @classmethod
    def from_degrees(cls, lower, upper) -> JointRanges:
        """Ranges from bounds in degrees (4,) each."""
        return cls(tuple(np.asarray(lower, float) * DEG), tuple(np.asarray(upper, float) * DEG))

    @property
    def low(self) -> np.ndarray:
        """Lower bounds, rad, shape (4,)."""
        return np.array(self.lower)

    @property
    def high(self) -> np.ndarray:
        """Upper bounds, rad, shape (4,)."""
        return np.array(self.upper)

    def intersection(self, other: JointRanges) -> JointRanges:
        """The angles both ranges allow (a brace on top of another)."""
        return JointRanges(tuple(np.maximum(self.low, other.low)), tuple(np.minimum(self.high, other.high)))

    def contains(self, q: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
        """Whether each joint vector lies within the ranges.

        Parameters
        ----------
        q : ndarray, shape (..., 4)
            Joint angles, rad.
        tolerance : float
            Slack allowed outside the bounds, rad.

        Returns
        -------
        ndarray of bool, shape (...)
        """
        q = np.asarray(q, float)
        return np.all((q >= self.low - tolerance) & (q <= self.high + tolerance), axis=-1)

    def clip(self, q: np.ndarray, margin: float = 0.0) -> np.ndarray:
        """``q`` (..., 4) moved into the ranges shrunk by ``margin`` rad on each side."""
        return np.clip(np.asarray(q, float), self.low + margin, self.high - margin)


HEALTHY = JointRanges.from_degrees([-45.0, 0.0, -90.0, 0.0], [135.0, 170.0, 70.0, 145.0])
"""A healthy adult's active range (AAOS normal values, as tabulated in Norkin &
White, *Measurement of Joint Motion*, 5th ed. 2016, Table A.1): shoulder flexion
and abduction 180°, horizontal abduction 45° and adduction 135° from the
coronal plane, internal rotation 70°, external rotation 90°, elbow flexion 150°.
Ours: elevation capped at 170° and elbow flexion at 145° (soft-tissue contact),
plane of elevation -45°..135° (horizontal abduction/adduction), extension behind
the body left out (it plays no part in dressing)."""

ELBOW_BRACE = JointRanges.from_degrees([-45.0, 0.0, -90.0, 30.0], [135.0, 170.0, 70.0, 90.0])
"""A hinged elbow brace with its range-of-motion stops set to 30°-90° of flexion,
a usual post-injury setting; the shoulder is free. Ours: the paper does not
give its braces' settings."""

SHOULDER_BRACE = JointRanges.from_degrees([0.0, 0.0, -70.0, 0.0], [110.0, 60.0, 40.0, 145.0])
"""A shoulder brace that keeps the arm low and in front: elevation at most 60°,
plane of elevation 0°-110° (no reaching behind or far across the body), axial
rotation -70°..40°; the elbow is free. Ours: a shoulder stabiliser of this kind
stops abduction and flexion well below the horizontal, a sling immobiliser
would leave no room for dressing."""

CONDITIONS = {
    "healthy": HEALTHY,
    "elbow": ELBOW_BRACE,
    "shoulder": SHOULDER_BRACE,
    "elbow+shoulder": ELBOW_BRACE.intersection(SHOULDER_BRACE),
}
"""The four conditions of Section V-B: no brace, elbow brace, shoulder brace and
both. Every limited range lies inside the healthy one, and the elbow+shoulder
range is the overlap of the other two."""

# ----------------------------------------------------------------- strength


@dataclass(frozen=True)
class Strength:
    """How hard and how fast the arm's joint motors may act.

    Attributes
    ----------
    max_torque : tuple of 4 floats
        Maximal voluntary joint torques beyond carrying the arm's weight,
        N·m, in :data:`ARM_JOINT_NAMES` order.
    comfortable_fraction : float
        Fraction of ``max_torque`` a user puts into an everyday or sudden
        move, and holds a posture with: 0.3 (ours; sustained efforts above
        15-20 % of maximum tire, and a person reaching or scratching is far
        from an all-out effort).
    max_speed : float
        Largest joint speed the motors allow, rad/s (ours: 2.5; everyday arm
        movements peak at 1-3 rad/s at shoulder and elbow).
    """

    max_torque: tuple[float, float, float, float]
    comfortable_fraction: float = 0.3
    max_speed: float = 2.5

    @classmethod
    def for_mass(cls, mass: float) -> Strength:
        """Strength in proportion to body mass, kg.

        Per kilogram: 0.55 N·m (horizontal ad/abduction, the plane of
        elevation), 0.70 (elevation), 0.40 (axial rotation), 0.50 (elbow).
        Ours, in the range of maximal isometric torques of young adults (e.g.
        Harbo, Brincks and Andersen 2012, Eur J Appl Physiol 112:267-275;
        Askew et al. 1987, Clin Orthop 222:261-266, elbow flexion about 0.8
        and extension 0.6 N·m/kg in men), taking the weaker of each agonist
        pair since a motor's bound is symmetric: 40, 50, 29, 36 N·m for 72 kg.
        """
        per_kg = np.array([0.55, 0.70, 0.40, 0.50])
        return cls(tuple(float(v) for v in per_kg * mass))

    def torque_bound(self, effort: str | float | tuple[float, ...]) -> np.ndarray:
        """Joint torques (4,) N·m for an effort level.

        Parameters
        ----------
        effort : {"comfortable", "max"}, float or sequence of 4 floats
            A named level, or the fraction of the maximum in (0, 1] for all
            joints or for each.
        """
        if isinstance(effort, str):
            if effort not in ("comfortable", "max"):
                raise ValueError(f"effort must be 'comfortable', 'max' or fractions in (0, 1], got {effort!r}")
            fraction = np.full(4, self.comfortable_fraction if effort == "comfortable" else 1.0)
        else:
            fraction = np.asarray(effort, float)
            fraction = np.full(4, float(fraction)) if fraction.ndim == 0 else fraction
            if fraction.shape != (4,) or not np.all((fraction > 0.0) & (fraction <= 1.0)):
                raise ValueError(f"effort must be 'comfortable', 'max' or fractions in (0, 1], got {effort!r}")
        return fraction * np.array(self.max_torque)


# ---------------------------------------------------------------- placement


@dataclass(frozen=True)
class Placement:
    """Where the user sits, in Baxter's base frame.

    The user sits upright on a stool facing the robot, a metre in front of it
    and to its right, the right arm held out across the front of the robot.
    The user frame has its origin on the seat under the trunk's midline, x
    forwards (the facing direction), y to the user's left, z up.

    The default was chosen by a search over the user's place, the rest
    postures and the gripper's orientation (:func:`follow_path` for every
    scenario, the notes' reachability advice): a seated user, because with a
    standing one the sleeve cannot reach the shoulder with the gripper outside
    the body; facing the robot, because then the gripper can hold the sleeve
    in front of the arm; here, because every scenario's path stays reachable
    with the user moved 5 cm forwards, backwards or sideways.

    Attributes
    ----------
    x, y : float
        The user frame's origin (on the seat under the trunk's midline), m.
    yaw : float
        Facing direction, rad from the base frame's x axis (π: facing the
        robot; the right arm, held out sideways, then points to +y, across
        the front of the robot, and the dressing path runs along -y).
    seat_height : float
        Height of the seat above the floor, m (ours: 0.45, a chair's).
    floor_height : float
        The floor's z, m (Baxter's pedestal stands on z = -0.93 m).
    """

    x: float = 1.00
    y: float = -0.90
    yaw: float = math.pi
    seat_height: float = 0.45
    floor_height: float = -0.93

    @property
    def origin(self) -> np.ndarray:
        """The user frame's origin, m, base frame, shape (3,)."""
        return np.array([self.x, self.y, self.floor_height + self.seat_height])

    def rotation(self) -> np.ndarray:
        """The user frame's axes in the base frame (3, 3): forward, left, up."""
        return _rot_z(np.asarray(self.yaw))

    def quaternion(self) -> list[float]:
        """The user frame's orientation, quaternion xyzw."""
        return [0.0, 0.0, math.sin(0.5 * self.yaw), math.cos(0.5 * self.yaw)]

    def shoulder_position(self, body: BodySize) -> np.ndarray:
        """The right shoulder joint centre, m, base frame, shape (3,)."""
        return self.to_world(np.array([0.0, -body.shoulder_offset, body.shoulder_height]))

    def to_world(self, points_user: np.ndarray) -> np.ndarray:
        """Points (..., 3) from the user frame to the base frame, m."""
        return np.asarray(points_user) @ self.rotation().T + self.origin

    def to_user(self, points_world: np.ndarray) -> np.ndarray:
        """Points (..., 3) from the base frame to the user frame, m."""
        return (np.asarray(points_world) - self.origin) @ self.rotation()


@dataclass(frozen=True)
class BodyShape:
    """One solid of the static body, in the user frame.

    Attributes
    ----------
    kind : {"box", "sphere", "capsule"}
    centre : tuple of 3 floats
        m, user frame.
    size : tuple of 3 floats
        Box: half extents, m. Sphere: (radius, 0, 0). Capsule: (radius,
        half the length between the cap centres, 0), m.
    axis : tuple of 3 floats
        A capsule's unit axis, user frame (ignored otherwise).
    colour : tuple of 4 floats
        RGBA for rendering.
    """

    kind: str
    centre: tuple[float, float, float]
    size: tuple[float, float, float]
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    colour: tuple[float, float, float, float] = (0.25, 0.45, 0.70, 1.0)

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distance (...) m from points (..., 3) in the user frame to the solid's surface."""
        p = np.asarray(points, float) - np.array(self.centre)
        if self.kind == "box":
            d = np.abs(p) - np.array(self.size)
            return np.linalg.norm(np.maximum(d, 0.0), axis=-1) + np.minimum(np.max(d, axis=-1), 0.0)
        if self.kind == "sphere":
            return np.linalg.norm(p, axis=-1) - self.size[0]
        axis = np.array(self.axis)
        along = np.clip(p @ axis, -self.size[1], self.size[1])
        return np.linalg.norm(p - along[..., None] * axis, axis=-1) - self.size[0]


SKIN_COLOUR = (0.87, 0.72, 0.60, 1.0)
SHIRT_COLOUR = (0.25, 0.45, 0.70, 1.0)
TROUSERS_COLOUR = (0.25, 0.25, 0.30, 1.0)
STOOL_COLOUR = (0.55, 0.40, 0.25, 1.0)


def body_shapes(body: BodySize, seat_height: float) -> list[BodyShape]:
    """The static body: trunk, head, thighs, shanks, the hanging left arm and the stool, in the user frame.

    Ours, from the body's dimensions: a trunk box of half-width
    :attr:`BodySize.torso_half_width` and half-depth
    :attr:`BodySize.torso_half_depth` from the seat to 3 cm above the shoulder
    joints; a head sphere of radius 0.06 H whose top is at the sitting height
    0.52 H (ANSUR's order); thighs of Winter's length along the seat, shanks
    down to the floor; a stool narrow enough for the right arm to hang beside it.
    """
    H, hw, hd = body.height, body.torso_half_width, body.torso_half_depth
    top = body.shoulder_height + 0.03
    head_r = 0.06 * H
    thigh_r, thigh = body.thigh_radius, WINTER_LENGTH_RATIOS["thigh"] * H
    knee_x, leg_y = thigh - thigh_r, 0.5 * hw
    shank_r = 0.7 * thigh_r
    shank_half = 0.5 * (seat_height + thigh_r - shank_r)
    left_arm = body.upper_arm_length + body.forearm_length + body.hand_length
    shapes = [
        BodyShape("box", (0.0, 0.0, 0.5 * top), (hd, hw, 0.5 * top), colour=SHIRT_COLOUR),
        BodyShape("sphere", (0.0, 0.0, 0.52 * H - head_r), (head_r, 0.0, 0.0), colour=SKIN_COLOUR),
        BodyShape("capsule", (0.0, 0.0, top + 0.5 * (0.52 * H - 2 * head_r - top)),
                  (0.4 * head_r, 0.5 * (0.52 * H - 2 * head_r - top), 0.0), colour=SKIN_COLOUR),
        BodyShape("capsule", (0.0, body.shoulder_offset, body.shoulder_height - 0.5 * left_arm),
                  (body.forearm_radius, 0.5 * left_arm - body.forearm_radius, 0.0), colour=SKIN_COLOUR),
        BodyShape("box", (0.0, 0.0, -0.5 * seat_height), (0.15, 0.8 * hw, 0.5 * seat_height), colour=STOOL_COLOUR),
    ]
    for side in (1.0, -1.0):
        shapes.append(BodyShape("capsule", (0.5 * knee_x, side * leg_y, thigh_r), (thigh_r, 0.5 * knee_x, 0.0),
                                axis=(1.0, 0.0, 0.0), colour=TROUSERS_COLOUR))
        shapes.append(BodyShape("capsule", (knee_x, side * leg_y, thigh_r - shank_half),
                                (shank_r, shank_half - shank_r, 0.0), colour=TROUSERS_COLOUR))
    return shapes


# ---------------------------------------------------------------- scenarios


@dataclass(frozen=True)
class Scenario:
    """One simulated participant with one (or no) brace.

    Attributes
    ----------
    name : str
        E.g. ``"user1-shoulder"``.
    user : str
        A key of :data:`USERS`.
    condition : str
        A key of :data:`CONDITIONS`.
    body : BodySize
    ranges : JointRanges
        The joint ranges the brace allows.
    rest : tuple of 4 floats
        The posture the arm is held in when dressing starts, rad: in front of
        the robot, within ``ranges``, and such that Baxter can follow the
        dressing path (see :func:`follow_path`).
    strength : Strength
    placement : Placement
    """

    name: str
    user: str
    condition: str
    body: BodySize
    ranges: JointRanges
    rest: tuple[float, float, float, float]
    strength: Strength
    placement: Placement = field(default_factory=Placement)

    @property
    def rest_posture(self) -> np.ndarray:
        """The rest posture's joint angles, rad, shape (4,)."""
        return np.array(self.rest)


REST_POSTURES = {
    "healthy": (10.0 * DEG, 80.0 * DEG, -80.0 * DEG, 20.0 * DEG),
    "elbow": (10.0 * DEG, 75.0 * DEG, -80.0 * DEG, 45.0 * DEG),
    "shoulder": (10.0 * DEG, 50.0 * DEG, -60.0 * DEG, 45.0 * DEG),
    "elbow+shoulder": (10.0 * DEG, 50.0 * DEG, -60.0 * DEG, 45.0 * DEG),
}
"""The arm held out sideways for dressing, per condition, rad: raised in
(nearly) the coronal plane, 80° or 75° free and 50° under the shoulder brace,
the elbow bent upwards by 20° (free) or 45° (at least the elbow brace's 30°),
so the dressing path runs across the front of the robot (-y). Chosen with
:class:`Placement`'s default by the reachability search (:func:`follow_path`)."""


def make_scenario(user: str, condition: str, placement: Placement | None = None) -> Scenario:
    """The scenario of ``user`` (a key of :data:`USERS`) under ``condition`` (a key of :data:`CONDITIONS`).

    Raises
    ------
    ValueError
        For an unknown user or condition.
    """
    if user not in USERS:
        raise ValueError(f"unknown user {user!r}: expected one of {sorted(USERS)}")
    if condition not in CONDITIONS:
        raise ValueError(f"unknown condition {condition!r}: expected one of {sorted(CONDITIONS)}")
    body = USERS[user]
    return Scenario(name=f"{user}-{condition}", user=user, condition=condition, body=body,
                    ranges=CONDITIONS[condition], rest=REST_POSTURES[condition],
                    placement=placement or Placement(), strength=Strength.for_mass(body.mass))


DRESSING_SCENARIOS = ("user1-shoulder", "user1-elbow", "user1-elbow+shoulder",
                      "user2-elbow", "user3-shoulder", "user4-elbow+shoulder")
"""The six scenarios of Section V-D, numbered 1-6 in this order.

Our reading of the paper: one user simulates all three limitations (V-B; the
V-C experiment is this user's shoulder limitation, scenario 1), then "three
other users simulate different movement limitations respectively": one each."""

MODELING_SCENARIOS = ("user1-healthy", "user1-elbow", "user1-shoulder", "user1-elbow+shoulder")
"""The V-B user under the four conditions (Figs 3 and 4)."""

HIERARCHY_SCENARIO = "user1-shoulder"
"""The V-C experiment: the shoulder-limited user who suddenly moves the arm."""

SCENARIOS = {name: make_scenario(*name.split("-", 1)) for name in dict.fromkeys(MODELING_SCENARIOS + DRESSING_SCENARIOS)}
"""Every scenario of Section V by name."""


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name`` (a key of :data:`SCENARIOS`).

    Raises
    ------
    ValueError
        For an unknown name; the message lists the known ones.
    """
    try:
        return SCENARIOS[name]
    except KeyError:
        raise ValueError(f"unknown scenario {name!r}: expected one of {list(SCENARIOS)}") from None


# ---------------------------------------------------------------- kinematics
def _rot_z(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1), np.stack([z, z, o], -1)], -2)


def _rot_x(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2)


def _rot_y(a: np.ndarray) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    z, o = np.zeros_like(c), np.ones_like(c)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1), np.stack([-s, z, c], -1)], -2)


JOINT_AXES = ((0.0, 0.0, 1.0), (-1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, -1.0, 0.0))
"""Each joint's axis in its parent frame; with every angle zero the arm hangs
along -z, the elbow's axis points to the user's right (-y), so positive angles
are elevation towards the plane's direction, internal rotation and flexion."""

HAND_POINT = 0.5
"""Where the skeleton's hand point lies on the hand, as a fraction of hand
length from the wrist: the middle of the palm, as OpenNI's hand joint."""

ARM_POINTS = ("shoulder", "elbow", "wrist", "hand", "fingertip")
"""The points :func:`arm_points` returns, in order."""


def arm_points(q: np.ndarray, body: BodySize, placement: Placement) -> np.ndarray:
    """Forward kinematics of the arm.

    Parameters
    ----------
    q : ndarray, shape (..., 4)
        Joint angles, rad, :data:`ARM_JOINT_NAMES` order.
    body : BodySize
    placement : Placement

    Returns
    -------
    ndarray, shape (..., 5, 3)
        The points of :data:`ARM_POINTS`: shoulder, elbow, wrist, hand point
        (:data:`HAND_POINT`) and fingertip, m, base frame.
    """
    q = np.asarray(q, float)
    upper = placement.rotation() @ _rot_z(q[..., 0]) @ _rot_x(-q[..., 1]) @ _rot_z(q[..., 2])
    fore = upper @ _rot_y(-q[..., 3])
    down = np.array([0.0, 0.0, -1.0])
    shoulder = np.broadcast_to(placement.shoulder_position(body), q.shape[:-1] + (3,))
    elbow = shoulder + body.upper_arm_length * (upper @ down)
    axis = fore @ down
    wrist = elbow + body.forearm_length * axis
    hand = wrist + HAND_POINT * body.hand_length * axis
    tip = wrist + body.hand_length * axis
    return np.stack([shoulder, elbow, wrist, hand, tip], axis=-2)


def arm_postures(q: np.ndarray, body: BodySize, placement: Placement) -> np.ndarray:
    """Postures of eq 5: ``[hand, elbow, shoulder]`` xyz, m, base frame, shape (..., 9), for ``q`` (..., 4) rad."""
    points = arm_points(q, body, placement)
    return np.concatenate([points[..., 3, :], points[..., 1, :], points[..., 0, :]], axis=-1)


def body_clearance(q: np.ndarray, body: BodySize, seat_height: float = 0.45) -> np.ndarray:
    """How far the forearm, hand and distal upper arm stay from the rest of the body.

    Distances to the solids of :func:`body_shapes` (trunk, head, legs, left
    arm, stool) from points along the segments' axes less the segments' radii.
    The proximal half of the upper arm, which meets the trunk at the shoulder
    anyway, is left out.

    Parameters
    ----------
    q : ndarray, shape (..., 4)
        Joint angles, rad.
    body : BodySize
    seat_height : float
        m.

    Returns
    -------
    ndarray, shape (...)
        The smallest distance between a segment's surface and the body, m;
        negative when they overlap.
    """
    pts = arm_points(q, body, Placement(0.0, 0.0, 0.0, 0.0, 0.0))
    shoulder, elbow, wrist, tip = pts[..., 0, :], pts[..., 1, :], pts[..., 2, :], pts[..., 4, :]
    samples, radii = [], []
    for a, b, r, fractions in ((shoulder, elbow, body.upper_arm_radius, np.linspace(0.5, 1.0, 3)),
                               (elbow, wrist, body.forearm_radius, np.linspace(0.0, 1.0, 5)),
                               (wrist, tip, body.hand_radius, np.linspace(0.0, 1.0, 3))):
        for f in fractions:
            samples.append(a + f * (b - a))
            radii.append(r)
    points = np.stack(samples, axis=-2)
    distance = np.min([shape.distance(points) for shape in body_shapes(body, seat_height)], axis=0)
    return np.min(distance - np.array(radii), axis=-1)


# -------------------------------------------------------------- trajectories
def minimum_jerk(s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The minimum-jerk profile 10s³ - 15s⁴ + 6s⁵ and its first two derivatives in s, for s in [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return (s**3 * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) ** 2, 60 * s * (1 - s) * (1 - 2 * s))


class JointTrajectory:
    """Joint angles through knots, minimum-jerk between consecutive ones.

    Each segment starts and ends at rest (Flash and Hogan 1985, the
    minimum-jerk model of point-to-point arm movements); a repeated knot is a
    pause. Before the first knot the trajectory holds the first posture, after
    the last the last. Between two knots every joint moves monotonically, so a
    trajectory whose knots lie within a range never leaves it.

    Parameters
    ----------
    times : ndarray, shape (K,)
        Knot times, s, strictly increasing.
    positions : ndarray, shape (K, 4)
        Joint angles at the knots, rad.
    """

    def __init__(self, times: np.ndarray, positions: np.ndarray):
        times = np.asarray(times, float)
        positions = np.asarray(positions, float)
        if times.ndim != 1 or positions.shape != (times.size, 4) or times.size < 1:
            raise ValueError(f"need K times and (K, 4) positions, got {times.shape} and {positions.shape}")
        if np.any(np.diff(times) <= 0):
            raise ValueError("knot times must be strictly increasing")
        if not (np.all(np.isfinite(times)) and np.all(np.isfinite(positions))):
            raise ValueError("knot times and positions must be finite")
        self.times = times
        self.positions = positions

    @classmethod
    def hold(cls, q: np.ndarray, time: float = 0.0) -> JointTrajectory:
        """A trajectory that holds ``q`` (4,) rad for ever."""
        return cls(np.array([time]), np.asarray(q, float)[None, :])

    @property
    def start(self) -> float:
        """Time of the first knot, s."""
        return float(self.times[0])

    @property
    def end(self) -> float:
        """Time of the last knot, s."""
        return float(self.times[-1])

    def evaluate(self, t: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """Joint angles (..., 4) rad and velocities (..., 4) rad/s at times ``t`` (...) s."""
        if isinstance(t, float) and self.times.size > 1:
            return self._evaluate_at(t)
        t = np.asarray(t, float)
        if self.times.size == 1:
            q = np.broadcast_to(self.positions[0], t.shape + (4,)).copy()
            return q, np.zeros_like(q)
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, self.times.size - 2)
        t0, t1 = self.times[k], self.times[k + 1]
        duration = t1 - t0
        s, ds, _ = minimum_jerk((t - t0) / duration)
        q0, q1 = self.positions[k], self.positions[k + 1]
        q = q0 + s[..., None] * (q1 - q0)
        qdot = (ds / duration)[..., None] * (q1 - q0)
        outside = (t < self.times[0]) | (t > self.times[-1])
        qdot[outside] = 0.0
        return q, qdot

    def _evaluate_at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`evaluate` at one time, in scalar arithmetic (the simulated user calls it every step)."""
        times = self.times
        k = min(max(bisect.bisect_right(times, t) - 1, 0), times.size - 2)
        t0, duration = float(times[k]), float(times[k + 1] - times[k])
        s = min(max((t - t0) / duration, 0.0), 1.0)
        q0, delta = self.positions[k], self.positions[k + 1] - self.positions[k]
        inside = times[0] <= t <= times[-1]
        speed = 30.0 * s * s * (1.0 - s) ** 2 / duration if inside else 0.0
        return q0 + (s**3 * (10.0 - 15.0 * s + 6.0 * s * s)) * delta, speed * delta

    def then(self, other: JointTrajectory) -> JointTrajectory:
        """This trajectory up to ``other``'s start, then ``other`` (the knots of this one before it)."""
        keep = self.times < other.start
        return JointTrajectory(np.concatenate([self.times[keep], other.times]),
                               np.concatenate([self.positions[keep], other.positions]))


def move_duration(delta: np.ndarray, peak_speed: float, shortest: float = 0.3) -> float:
    """Duration of a minimum-jerk move, s, whose fastest joint peaks at ``peak_speed`` rad/s.

    A minimum-jerk move of amplitude A over T peaks at 1.875 A / T.

    Parameters
    ----------
    delta : ndarray, shape (4,)
        Joint displacement, rad.
    peak_speed : float
        rad/s.
    shortest : float
        Lower bound on the duration, s.
    """
    return max(shortest, 1.875 * float(np.max(np.abs(delta))) / peak_speed)


@dataclass(frozen=True)
class RandomMotionConfig:
    """Random arm motion for recording (the "move your arm randomly" of Section IV-A).

    Moves go between joint-space targets drawn uniformly within the scenario's
    ranges, each a minimum-jerk move whose fastest joint peaks at a speed drawn
    uniformly from ``peak_speed``; the arm rests a random while between moves.
    A target that would bring the forearm or hand into the body
    (:func:`body_clearance` below ``clearance``) is drawn again; a move that
    would pass through the body goes round it through a free intermediate
    posture near its midpoint (first with the elbow bent, as people do), or
    is drawn again. All ours.

    Attributes
    ----------
    peak_speed : tuple of 2 floats
        Range of peak joint speeds, rad/s (ours: 0.8-1.8).
    pause : tuple of 2 floats
        Range of pauses between moves, s (ours: 0-0.3).
    clearance : float
        Smallest distance kept from the body, m (ours: 0.01).
    margin : float
        Targets are drawn this far inside each range, rad (ours: 0.01).
    via_tries : int
        Random intermediate postures tried for a move that would pass
        through the body (ours: 8).
    via_spread : float
        How far from the midpoint they are drawn, as a fraction of each
        joint's range (ours: 0.25).
    """

    peak_speed: tuple[float, float] = (0.8, 1.8)
    pause: tuple[float, float] = (0.0, 0.3)
    clearance: float = 0.01
    margin: float = 0.01
    via_tries: int = 8
    via_spread: float = 0.25


def _reflect(q: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """``q`` folded back into [low, high] at the bounds, joint by joint (once is enough for steps below the range)."""
    q = np.where(q < low, 2 * low - q, q)
    q = np.where(q > high, 2 * high - q, q)
    return np.clip(q, low, high)


def random_motion(scenario: Scenario, duration: float, rng: np.random.Generator,
                  config: RandomMotionConfig | None = None, start: np.ndarray | None = None) -> JointTrajectory:
    """A seeded random arm motion within the scenario's ranges, from time 0.

    Parameters
    ----------
    scenario : Scenario
        Gives the ranges and the body (for the torso clearance).
    duration : float
        The motion lasts at least this long, s.
    rng : numpy.random.Generator
        The only source of randomness: the same generator state gives the
        same motion.
    config : RandomMotionConfig, optional
    start : ndarray, shape (4,), optional
        Starting posture, rad; the scenario's rest posture by default.

    Returns
    -------
    JointTrajectory
        Its knots all lie within ``scenario.ranges``.
    """
    config = config or RandomMotionConfig()
    ranges, body = scenario.ranges, scenario.body
    q = scenario.rest_posture if start is None else np.asarray(start, float)
    if not ranges.contains(q):
        raise ValueError(f"start posture {q} is outside the ranges of {scenario.name}")
    times, knots = [0.0], [q]
    t = 0.0
    low, high = ranges.low + config.margin, ranges.high - config.margin
    spread = config.via_spread * (high - low)
    seat = scenario.placement.seat_height

    def clear(a: np.ndarray, b: np.ndarray) -> bool:
        s = minimum_jerk(np.linspace(0.0, 1.0, 12))[0]
        return bool(np.min(body_clearance(a + s[:, None] * (b - a), body, seat)) >= config.clearance)

    while t < duration:
        for _ in range(100):
            target = rng.uniform(low, high)
            speed = rng.uniform(*config.peak_speed)
            if not clear(target, target):
                continue
            if clear(q, target):
                route = [target]
                break
            # go round the body through a free posture near the midpoint (the elbow bent, as people do first)
            mid = 0.5 * (q + target)
            vias = [np.where(np.arange(4) == 3, high, mid)]
            vias += [_reflect(mid + rng.uniform(-spread, spread), low, high) for _ in range(config.via_tries)]
            route = next(([via, target] for via in vias if clear(q, via) and clear(via, target)), None)
            if route is not None:
                break
        else:
            raise RuntimeError(f"no collision-free random move found from {q} in {scenario.name}")
        for knot in route:
            t += move_duration(knot - q, speed)
            times.append(t)
            knots.append(knot)
            q = knot
        pause = rng.uniform(*config.pause)
        if pause > 0.0:
            t += pause
            times.append(t)
            knots.append(q)
    return JointTrajectory(np.array(times), np.array(knots))


# -------------------------------------------------------------- perturbations
PERTURBATION_TARGETS = {
    "move_to_fixed": (60.0 * DEG, 40.0 * DEG, -20.0 * DEG, 45.0 * DEG),
    "grasp_bottle": (60.0 * DEG, 30.0 * DEG, -20.0 * DEG, 20.0 * DEG),
    "scratch": (70.0 * DEG, 60.0 * DEG, -40.0 * DEG, 135.0 * DEG),
}
"""Where each sudden move goes, rad, before it is clipped to the scenario's
ranges (ours). All three swing the arm forwards, towards the robot, so the arm
pushes the sleeve and the gripper in front of it:

* ``"move_to_fixed"``: the V-C move, the arm brought forwards to a fixed
  posture in front of the chest (plane of elevation 60°, elevation 40°,
  elbow bent to 45°: with the elbow bent to 90° the sleeve, held at a
  fixed orientation and unable to turn the corner, often stuck at the
  elbow);
* ``"grasp_bottle"``: reaching forwards and down to a bottle on a low table
  (elbow opened to 20°, upper arm lowered to 30°: the hand 0.37 m in front
  of the trunk at seat level);
* ``"scratch"``: the hand to the chin (elbow bent to 135°, or as far as the
  brace allows), held, then back to where the move started.

Every move keeps the arm at least 4 cm from the body in every scenario.
"""

PERTURBATIONS = tuple(PERTURBATION_TARGETS)
"""Names of the sudden moves."""


@dataclass(frozen=True)
class PerturbationConfig:
    """Timing of a sudden move.

    Attributes
    ----------
    peak_speed : float
        Peak speed of the fastest joint, rad/s (ours: 2.0, a quick but
        everyday move; below :attr:`Strength.max_speed`).
    hold : float
        How long ``"scratch"`` stays at the face before going back, s (ours: 1.5).
    margin : float
        Distance kept inside the scenario's ranges, rad (ours: 0.05).
    """

    peak_speed: float = 2.0
    hold: float = 1.5
    margin: float = 0.05


def perturbation_target(scenario: Scenario, name: str, margin: float = 0.05) -> np.ndarray:
    """Joint angles (4,) rad a sudden move called ``name`` goes to, clipped ``margin`` rad inside the ranges."""
    if name not in PERTURBATION_TARGETS:
        raise ValueError(f"unknown perturbation {name!r}: expected one of {list(PERTURBATIONS)}")
    return scenario.ranges.clip(np.array(PERTURBATION_TARGETS[name]), margin)


def perturbation(scenario: Scenario, name: str, start: float, q_from: np.ndarray | None = None,
                 duration: float | None = None, config: PerturbationConfig | None = None) -> JointTrajectory:
    """A sudden move: a minimum-jerk move to a fixed posture, then a hold.

    Parameters
    ----------
    scenario : Scenario
    name : str
        One of :data:`PERTURBATIONS`.
    start : float
        When the move begins, s (scene time when driving a
        :class:`SimulatedUser`).
    q_from : ndarray, shape (4,), optional
        The posture the move starts from, rad; the rest posture by default.
    duration : float, optional
        Duration of the move, s; by default such that the fastest joint
        peaks at ``config.peak_speed``.
    config : PerturbationConfig, optional

    Returns
    -------
    JointTrajectory
        Holds ``q_from`` until ``start``, moves, then holds the target (and
        for ``"scratch"``, after ``config.hold`` s, moves back the same way
        and holds ``q_from``).
    """
    config = config or PerturbationConfig()
    q0 = scenario.rest_posture if q_from is None else np.asarray(q_from, float)
    target = perturbation_target(scenario, name, config.margin)
    if duration is None:
        duration = move_duration(target - q0, config.peak_speed)
    if duration <= 0:
        raise ValueError(f"duration must be positive, got {duration}")
    times, knots = [start, start + duration], [q0, target]
    if name == "scratch":
        times += [times[-1] + config.hold, times[-1] + config.hold + duration]
        knots += [target, q0]
    return JointTrajectory(np.array(times), np.array(knots))


# -------------------------------------------------------------------- camera


@dataclass(frozen=True)
class CameraConfig:
    """The depth camera's skeleton tracker (ASUS Xtion Pro + OpenNI, Section V-A).

    Each joint's position is read with Gaussian noise that is correlated from
    frame to frame (first-order autoregressive), and whole frames are lost in
    short bursts when the tracker loses the arm.

    Attributes
    ----------
    rate : float
        Frame rate, Hz (the paper's: 30).
    noise_std : float
        Standard deviation of each coordinate's noise, m (ours: 0.015; the
        OpenNI/Kinect v1 skeleton jitters by 1-2 cm on the arm joints and is
        off by several cm more in fast motion or partial occlusion: Livingston
        et al. 2012, IEEE VR, "Performance measurements for the Microsoft
        Kinect skeleton"; Wang et al. 2015, "Evaluation of pose tracking
        accuracy in the first and second generations of Microsoft Kinect").
    noise_correlation : float
        Frame-to-frame correlation of the noise in [0, 1) (ours: 0.6; the
        tracker smooths over a few frames).
    dropout_probability : float
        Chance per frame that a dropout begins, (ours: 0.01, a lost skeleton
        every 3 s or so).
    dropout_mean_frames : float
        Mean length of a dropout, frames (geometric; ours: 4).
    """

    rate: float = 30.0
    noise_std: float = 0.015
    noise_correlation: float = 0.6
    dropout_probability: float = 0.01
    dropout_mean_frames: float = 4.0

    def __post_init__(self):
        if not (self.rate > 0 and self.noise_std >= 0 and 0 <= self.noise_correlation < 1
                and 0 <= self.dropout_probability < 1 and self.dropout_mean_frames >= 1):
            raise ValueError(f"invalid camera settings: {self}")


def skeleton_readout(postures: np.ndarray, rng: np.random.Generator,
                     config: CameraConfig | None = None) -> tuple[np.ndarray, np.ndarray]:
    """What the skeleton tracker reports for a sequence of true postures.

    Parameters
    ----------
    postures : ndarray, shape (N, 9)
        True ``[hand, elbow, shoulder]`` positions, m, base frame, one per
        camera frame (at ``config.rate``).
    rng : numpy.random.Generator
    config : CameraConfig, optional

    Returns
    -------
    readings : ndarray, shape (N, 9)
        The noisy positions, m; NaN on dropped frames.
    valid : ndarray of bool, shape (N,)
        False on dropped frames.
    """
    config = config or CameraConfig()
    postures = np.asarray(postures, float)
    n = postures.shape[0]
    rho = config.noise_correlation
    white = rng.standard_normal((n, 9)) * config.noise_std
    gain = math.sqrt(1.0 - rho * rho)
    # AR(1) noise, stationary from the first frame: e[0] = w[0], e[k] = rho e[k-1] + gain w[k]
    noise = lfilter([gain], [1.0, -rho], white, axis=0, zi=(1.0 - gain) * white[:1])[0] if n else white
    valid = np.ones(n, bool)
    starts = np.flatnonzero(rng.random(n) < config.dropout_probability)
    lengths = rng.geometric(1.0 / config.dropout_mean_frames, starts.size)
    for k, length in zip(starts, lengths):
        valid[k:k + length] = False
    readings = postures + noise
    readings[~valid] = np.nan
    return readings, valid


# -------------------------------------------------------------- the body


@dataclass(frozen=True)
class ArmMotorConfig:
    """How the arm's joint motors track their commands.

    Attributes
    ----------
    position_gain : float
        pybullet's ``positionGain``: fraction of the position error corrected
        per physics step (ours: 0.1, a 0.05 s time constant at 200 Hz).
    velocity_gain : float
        pybullet's ``velocityGain`` on the commanded velocity (ours: 1.0).
    """

    position_gain: float = 0.1
    velocity_gain: float = 1.0


class SimulatedUser:
    """The simulated user in a :class:`Scene`: a static torso and a driven right arm.

    The torso (trunk, head, legs and a hanging left arm) is one fixed body
    with collision shapes. The right arm is a pybullet multibody fixed at the
    shoulder joint centre: three revolute shoulder joints with near-massless
    (1 g) intermediate links, then the upper arm, forearm (elbow revolute) and
    hand (fixed to the forearm), each a capsule placed along its segment,
    with Dempster's masses and inertias. The brace's ranges are the joints'
    limits (pybullet's joint-limit constraints: a 100 N·m push gains about
    3°, as a brace gives a little). The arm does not collide with the torso (the planned motions
    keep clear of it, :func:`body_clearance`); it collides with everything
    else.

    Every physics step the user carries the arm's weight: an upward force
    m·g at each link's centre of mass cancels gravity (the 1 g shoulder
    links, whose centres lie on the joint axes, aside), as a person
    holds up a relaxed arm without resisting a move in any direction. On top
    of that the arm's motors track the commanded :class:`JointTrajectory`
    (position and velocity) with POSITION_CONTROL, each joint's torque
    bounded by the effort level's share of the user's strength and its speed
    by :attr:`Strength.max_speed`. A blocked arm therefore presses with a
    force set by its strength, and a stronger push moves it. (Motors bounded
    by |g(q)| plus that share, the earlier model, resisted a lift by up to
    twice the arm's weight: a relaxed arm being dressed held the sleeve back
    at about 4 N.)

    Parameters
    ----------
    scene : Scene
    scenario : Scenario
    motors : ArmMotorConfig, optional
    """

    def __init__(self, scene: Scene, scenario: Scenario, motors: ArmMotorConfig | None = None):
        self.scene = scene
        self.scenario = scenario
        self.motors = motors or ArmMotorConfig()
        self.client = scene.client
        self.torso = self._build_torso()
        self.arm = self._build_arm()
        for link in range(pb.getNumJoints(self.arm, physicsClientId=self.client)):
            pb.setCollisionFilterPair(self.torso, self.arm, -1, link, 0, physicsClientId=self.client)
        lo, hi = scenario.ranges.low, scenario.ranges.high
        for j in range(4):
            pb.changeDynamics(self.arm, j, jointLowerLimit=float(lo[j]), jointUpperLimit=float(hi[j]),
                              linearDamping=0.0, angularDamping=0.0, jointDamping=0.0,
                              physicsClientId=self.client)
        self._trajectory = JointTrajectory.hold(scenario.rest_posture)
        self._strength_bound = scenario.strength.torque_bound("comfortable")
        self._last_command = None
        self._links = list(range(pb.getNumJoints(self.arm, physicsClientId=self.client)))
        masses = {link: pb.getDynamicsInfo(self.arm, link, physicsClientId=self.client)[0] for link in self._links}
        self._links = [link for link in self._links if masses[link] > INTERMEDIATE_LINK_MASS]
        self._weights = [[0.0, 0.0, -scene.config.gravity * masses[link]] for link in self._links]
        self.reset(scenario.rest_posture)
        scene.add_pre_step(self._drive)

    # ------------------------------------------------------------ building
    def _build_torso(self) -> int:
        c, placement = self.client, self.scenario.placement
        shapes = body_shapes(self.scenario.body, placement.seat_height)
        geometry = {"box": pb.GEOM_BOX, "sphere": pb.GEOM_SPHERE, "capsule": pb.GEOM_CAPSULE}
        kinds = [geometry[shape.kind] for shape in shapes]
        half_extents = [list(shape.size) if shape.kind == "box" else [0.0] * 3 for shape in shapes]
        radii = [0.0 if shape.kind == "box" else shape.size[0] for shape in shapes]
        lengths = [2.0 * shape.size[1] if shape.kind == "capsule" else 0.0 for shape in shapes]
        positions = [list(shape.centre) for shape in shapes]
        orientations = [quat_z_to(np.array(shape.axis)).tolist() for shape in shapes]
        collision = pb.createCollisionShapeArray(shapeTypes=kinds, halfExtents=half_extents, radii=radii,
                                                 lengths=lengths, collisionFramePositions=positions,
                                                 collisionFrameOrientations=orientations, physicsClientId=c)
        visual = pb.createVisualShapeArray(shapeTypes=kinds, halfExtents=half_extents, radii=radii, lengths=lengths,
                                           visualFramePositions=positions, visualFrameOrientations=orientations,
                                           rgbaColors=[list(shape.colour) for shape in shapes], physicsClientId=c)
        return pb.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=collision, baseVisualShapeIndex=visual,
                                  basePosition=placement.origin.tolist(), baseOrientation=placement.quaternion(),
                                  physicsClientId=c)

    def _build_arm(self) -> int:
        body, c = self.scenario.body, self.client
        lengths, radii, masses = body.segment_lengths, body.segment_radii, body.segment_masses
        collisions, visuals, coms = [-1, -1], [-1, -1], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]
        for k, segment in enumerate(SEGMENTS):
            length, radius = lengths[k], radii[k]
            # the hand's capsule ends at the fingertip; the others span joint to joint
            height = length - radius if segment == "hand" else length
            centre = [0.0, 0.0, -0.5 * height]
            collisions.append(pb.createCollisionShape(pb.GEOM_CAPSULE, radius=radius, height=height,
                                                      collisionFramePosition=centre, physicsClientId=c))
            visuals.append(pb.createVisualShape(pb.GEOM_CAPSULE, radius=radius, length=height,
                                                visualFramePosition=centre, rgbaColor=list(SKIN_COLOUR),
                                                physicsClientId=c))
            coms.append([0.0, 0.0, -WINTER_SEGMENT_INERTIA[segment][1] * length])
        link_positions = [[0, 0, 0], [0, 0, 0], [0, 0, 0], [0, 0, -lengths[0]], [0, 0, -lengths[1]]]
        placement = self.scenario.placement
        arm = pb.createMultiBody(
            baseMass=0.0, basePosition=placement.shoulder_position(body).tolist(),
            baseOrientation=placement.quaternion(),
            linkMasses=[INTERMEDIATE_LINK_MASS, INTERMEDIATE_LINK_MASS, *masses.tolist()],
            linkCollisionShapeIndices=collisions, linkVisualShapeIndices=visuals,
            linkPositions=link_positions, linkOrientations=[[0, 0, 0, 1]] * 5,
            linkInertialFramePositions=coms, linkInertialFrameOrientations=[[0, 0, 0, 1]] * 5,
            linkParentIndices=[0, 1, 2, 3, 4],
            linkJointTypes=[pb.JOINT_REVOLUTE] * 4 + [pb.JOINT_FIXED],
            linkJointAxis=[list(a) for a in JOINT_AXES] + [[0, 0, 1]],
            physicsClientId=c)
        # Dempster's inertias about each segment's centre of mass; a cylinder's about its long axis
        for k, segment in enumerate(SEGMENTS):
            transverse = masses[k] * (WINTER_SEGMENT_INERTIA[segment][2] * lengths[k]) ** 2
            axial = 0.5 * masses[k] * radii[k] ** 2
            pb.changeDynamics(arm, 2 + k, localInertiaDiagonal=[transverse, transverse, axial], physicsClientId=c)
        for j in (0, 1):
            pb.changeDynamics(arm, j, localInertiaDiagonal=[1e-6] * 3, physicsClientId=c)
        return arm

    # --------------------------------------------------------------- state
    def joint_positions(self) -> np.ndarray:
        """The arm's joint angles, rad, shape (4,)."""
        return np.array([s[0] for s in pb.getJointStates(self.arm, range(4), physicsClientId=self.client)])

    def joint_velocities(self) -> np.ndarray:
        """The arm's joint velocities, rad/s, shape (4,)."""
        return np.array([s[1] for s in pb.getJointStates(self.arm, range(4), physicsClientId=self.client)])

    def motor_torques(self) -> np.ndarray:
        """The torques the arm's motors applied in the last physics step, N·m, shape (4,)."""
        return np.array([s[3] for s in pb.getJointStates(self.arm, range(4), physicsClientId=self.client)])

    def gravity_torques(self) -> np.ndarray:
        """Torques (4,) N·m that hold the arm still against gravity at its current posture."""
        q = self.joint_positions().tolist()
        return np.asarray(pb.calculateInverseDynamics(self.arm, q, [0.0] * 4, [0.0] * 4,
                                                      physicsClientId=self.client))

    def points(self) -> np.ndarray:
        """The :data:`ARM_POINTS` (shoulder, elbow, wrist, hand point, fingertip) as simulated, m, base frame, (5, 3).

        Ground truth, for evaluation only: the assistant must not read it
        after initialisation.
        """
        c = self.client
        shoulder = np.asarray(pb.getBasePositionAndOrientation(self.arm, physicsClientId=c)[0])
        states = pb.getLinkStates(self.arm, [3, 4], computeForwardKinematics=True, physicsClientId=c)
        elbow, wrist = np.asarray(states[0][4]), np.asarray(states[1][4])
        axis = quat_to_matrix(np.asarray(states[1][5])) @ np.array([0.0, 0.0, -1.0])
        length = self.scenario.body.hand_length
        return np.stack([shoulder, elbow, wrist, wrist + HAND_POINT * length * axis, wrist + length * axis])

    def posture(self) -> np.ndarray:
        """True ``[hand, elbow, shoulder]`` positions, m, base frame, shape (9,) (ground truth, eq 5)."""
        p = self.points()
        return np.concatenate([p[3], p[1], p[0]])

    def segment_link(self, segment: str) -> int:
        """The pybullet link index of ``segment`` (one of :data:`SEGMENTS`) in :attr:`arm`."""
        if segment not in SEGMENTS:
            raise ValueError(f"unknown segment {segment!r}: expected one of {SEGMENTS}")
        return 2 + SEGMENTS.index(segment)

    # ------------------------------------------------------------- command
    def reset(self, q: np.ndarray) -> None:
        """Teleport the arm to ``q`` (4,) rad at rest and hold it there."""
        q = self._check_posture(q)
        for j in range(4):
            pb.resetJointState(self.arm, j, float(q[j]), 0.0, physicsClientId=self.client)
        self._trajectory = JointTrajectory.hold(q)

    def follow(self, trajectory: JointTrajectory, effort: str | float | tuple[float, ...] = "comfortable") -> None:
        """Drive the arm along ``trajectory`` (times are scene times, s).

        Parameters
        ----------
        trajectory : JointTrajectory
            Its knots must lie within the scenario's ranges.
        effort : {"comfortable", "max"}, float or sequence of 4 floats
            Share of the user's strength the motors may use (the weight is carried apart)
            (:meth:`Strength.torque_bound`).
        """
        if not np.all(self.scenario.ranges.contains(trajectory.positions, tolerance=1e-9)):
            raise ValueError(f"trajectory leaves the joint ranges of {self.scenario.name}")
        self._strength_bound = self.scenario.strength.torque_bound(effort)
        self._trajectory = trajectory
        self._last_command = None

    def hold(self, q: np.ndarray | None = None, effort: str | float | tuple[float, ...] = "comfortable") -> None:
        """Hold ``q`` (4,) rad (the current posture by default)."""
        q = self.joint_positions() if q is None else q
        self.follow(JointTrajectory.hold(self._check_posture(self.scenario.ranges.clip(q))), effort)

    def perturb(self, name: str, start: float | None = None, duration: float | None = None,
                config: PerturbationConfig | None = None) -> JointTrajectory:
        """Start a sudden move (:func:`perturbation`) from the commanded posture.

        Parameters
        ----------
        name : str
            One of :data:`PERTURBATIONS`.
        start : float, optional
            Scene time the move begins, s; now by default.
        duration, config
            As for :func:`perturbation`.

        Returns
        -------
        JointTrajectory
            The trajectory the arm now follows.
        """
        start = self.scene.time if start is None else start
        q_from = self._trajectory.evaluate(start)[0]
        trajectory = perturbation(self.scenario, name, start, q_from, duration, config)
        self.follow(trajectory, "comfortable")
        return trajectory

    @property
    def trajectory(self) -> JointTrajectory:
        """The joint trajectory the arm is following."""
        return self._trajectory

    def torque_limits(self) -> np.ndarray:
        """The motors' current torque bounds, N·m, shape (4,): the effort's share of strength."""
        return self._strength_bound.copy()

    def _drive(self, dt: float) -> None:
        c = self.client
        states = pb.getLinkStates(self.arm, self._links, physicsClientId=c)
        for link, state, weight in zip(self._links, states, self._weights):
            pb.applyExternalForce(self.arm, link, weight, state[0], pb.WORLD_FRAME, physicsClientId=c)
        q_ref, qdot_ref = self._trajectory.evaluate(self.scene.time + dt)
        forces = self._strength_bound
        command = (q_ref.tolist(), qdot_ref.tolist(), forces.tolist())
        if command == self._last_command:  # holding still: the motors keep the command they have
            return
        self._last_command = command
        speed = self.scenario.strength.max_speed
        for j in range(4):
            pb.setJointMotorControl2(self.arm, j, pb.POSITION_CONTROL, targetPosition=float(q_ref[j]),
                                     targetVelocity=float(qdot_ref[j]), force=float(forces[j]),
                                     positionGain=self.motors.position_gain,
                                     velocityGain=self.motors.velocity_gain, maxVelocity=speed,
                                     physicsClientId=self.client)

    def _check_posture(self, q) -> np.ndarray:
        q = np.asarray(q, float)
        if q.shape != (4,) or not np.all(np.isfinite(q)):
            raise ValueError(f"arm posture must be 4 finite angles, got {q}")
        if not self.scenario.ranges.contains(q, tolerance=1e-9):
            raise ValueError(f"posture {q} is outside the joint ranges of {self.scenario.name}")
        return q


INTERMEDIATE_LINK_MASS = 1e-3
"""Mass of the two shoulder links between the revolute joints, kg (near-massless;
pybullet's multibodies need a positive mass)."""



class SkeletonCamera:
    """The depth camera's skeleton read-out of a :class:`SimulatedUser`.

    Call :meth:`read` once per camera frame (at :attr:`CameraConfig.rate`);
    the noise is correlated from one call to the next, as in
    :func:`skeleton_readout`.

    Parameters
    ----------
    user : SimulatedUser
    rng : numpy.random.Generator
    config : CameraConfig, optional
    """

    def __init__(self, user: SimulatedUser, rng: np.random.Generator, config: CameraConfig | None = None):
        self.user = user
        self.rng = rng
        self.config = config or CameraConfig()
        self._noise = rng.standard_normal(9) * self.config.noise_std
        self._dropped_frames = 0

    def read(self) -> np.ndarray | None:
        """One frame: the noisy ``[hand, elbow, shoulder]`` (9,) m, base frame, or None if dropped."""
        cfg = self.config
        rho = cfg.noise_correlation
        self._noise = rho * self._noise + math.sqrt(1 - rho * rho) * self.rng.standard_normal(9) * cfg.noise_std
        if self._dropped_frames == 0 and self.rng.random() < cfg.dropout_probability:
            self._dropped_frames = int(self.rng.geometric(1.0 / cfg.dropout_mean_frames))
        if self._dropped_frames > 0:
            self._dropped_frames -= 1
            return None
        return self.user.posture() + self._noise


# ---------------------------------------------------------------- reachability
SLEEVE_OFFSET = np.array([0.0, 0.0, 0.12])
"""The sleeve opening's centre in the gripper frame, m: 12 cm out along the
approach axis, beyond the fingertips, so the fingers (holding the opening's
edge) stay clear of the arm passing through it (the notes: centred on the
gripper, the fingers hit the hand). The controller's task point."""

DRESSING_APPROACH = (0.0, 0.0, 0.0)
"""Heading, downward tilt and roll (rad, :func:`approach_orientation`) of the
gripper while dressing: the approach axis horizontal along +x (away from the
robot, towards the user's front), the closing axis vertical. The sleeve
opening is then 12 cm in front of the fingertips, in the plane x-z across the
arm's path; at the shoulder the gripper is in front of it, clear of the trunk.
Chosen by the reachability search, which also tried the gripper pointing down
(it cannot lift the sleeve above z = 0.37 m within the joint limits) and tilts
of -15° to 30° (fewer placements reachable)."""


def approach_orientation(heading: float, tilt: float, roll: float = 0.0) -> np.ndarray:
    """Gripper orientation whose approach (z) axis points along ``heading``, ``tilt`` down.

    Parameters
    ----------
    heading : float
        Direction of the approach axis about the base z axis, rad from +x.
    tilt : float
        Angle of the approach axis below the horizontal, rad (not ±π/2).
    roll : float
        Rotation about the approach axis, rad; at 0 the gripper's x axis is
        horizontal and its closing (y) axis in the vertical plane through the
        approach axis.

    Returns
    -------
    ndarray, shape (4,)
        Quaternion xyzw, base frame.
    """
    z = np.array([math.cos(heading) * math.cos(tilt), math.sin(heading) * math.cos(tilt), -math.sin(tilt)])
    x = np.cross([0.0, 0.0, 1.0], z)
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    c, s = math.cos(roll), math.sin(roll)
    return _quat_from_matrix(np.column_stack([c * x + s * y, -s * x + c * y, z]))


def _quat_from_matrix(R: np.ndarray) -> np.ndarray:
    w = math.sqrt(max(0.0, 1.0 + R[0, 0] + R[1, 1] + R[2, 2])) / 2
    x = math.copysign(math.sqrt(max(0.0, 1.0 + R[0, 0] - R[1, 1] - R[2, 2])) / 2, R[2, 1] - R[1, 2])
    y = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] + R[1, 1] - R[2, 2])) / 2, R[0, 2] - R[2, 0])
    z = math.copysign(math.sqrt(max(0.0, 1.0 - R[0, 0] - R[1, 1] + R[2, 2])) / 2, R[1, 0] - R[0, 1])
    q = np.array([x, y, z, w])
    return q / np.linalg.norm(q)


DRESSING_ORIENTATION = approach_orientation(*DRESSING_APPROACH)
"""The gripper's orientation held through the whole dressing (Section III-C),
quaternion xyzw, base frame (from :data:`DRESSING_APPROACH`)."""

ROBOT_JOINT_MARGIN = 0.1
"""Distance every Baxter joint keeps from its limits along the dressing path, rad
(the notes: a joint on its limit biases eq 2)."""


def dressing_path(posture: np.ndarray, spacing: float = 0.02) -> np.ndarray:
    """The initial dressing path of Section IV-A: hand → elbow → shoulder, sampled.

    Parameters
    ----------
    posture : ndarray, shape (9,)
        ``[hand, elbow, shoulder]``, m, base frame.
    spacing : float
        Largest distance between consecutive samples, m.

    Returns
    -------
    ndarray, shape (K, 3)
        Points from the hand to the shoulder, both included, through the elbow.
    """
    hand, elbow, shoulder = np.asarray(posture, float).reshape(3, 3)
    points = []
    for a, b in ((hand, elbow), (elbow, shoulder)):
        n = max(1, math.ceil(np.linalg.norm(b - a) / spacing))
        points.extend(a + (b - a) * k / n for k in range(n))
    points.append(shoulder)
    return np.array(points)


@dataclass(frozen=True)
class PathFollowing:
    """How far Baxter could follow a path at a fixed orientation (:func:`follow_path`).

    Attributes
    ----------
    points : ndarray, shape (K, 3)
        The path, m, base frame.
    joint_positions : ndarray, shape (k, 7)
        Right-arm configurations that put the task point on the first k
        points, rad.
    reached : bool
        True when k = K.
    position_error : float
        Largest task-point error over the reached points, m.
    orientation_error : float
        Largest gripper orientation error over them, rad.
    joint_margin : float
        Smallest distance of any joint from its limit over them, rad.
    largest_joint_step : float
        Largest change of a joint between consecutive points, rad.
    clearance : float
        Smallest distance between the robot and the obstacles over them, m
        (inf without obstacles).
    """

    points: np.ndarray
    joint_positions: np.ndarray
    reached: bool
    position_error: float
    orientation_error: float
    joint_margin: float
    largest_joint_step: float
    clearance: float

    @property
    def fraction(self) -> float:
        """Fraction of the path's points reached."""
        return len(self.joint_positions) / len(self.points)


ROBOT_START_GUESSES = (
    np.array([-0.14, 0.95, 1.03, 1.94, -1.04, -1.29, -0.01]),
    np.array([-0.43, 0.92, 0.56, 1.57, -1.35, -1.31, 0.56]),
    NEUTRAL_POSTURE["right"],
    np.array([0.35, -0.25, 1.0, 1.3, -0.8, 1.1, 0.5]),
)
"""Starting guesses for the inverse kinematics at a path's first point, rad:
the right arm at the hand of the healthy and of the shoulder-limited V-B user
in the default placement (found by the search), Baxter's neutral posture and
one more."""


def follow_path(robot: Baxter, points: np.ndarray, orientation: np.ndarray = DRESSING_ORIENTATION,
                offset: np.ndarray = SLEEVE_OFFSET, margin: float = ROBOT_JOINT_MARGIN,
                obstacles: tuple[int, ...] = (), clearance: float = 0.01, start: np.ndarray | None = None,
                arm: str = "right", position_tolerance: float = 1e-3, orientation_tolerance: float = 2e-3,
                largest_step: float = 0.25) -> PathFollowing:
    """Whether Baxter's task point can follow ``points`` with the gripper at a fixed orientation.

    Inverse kinematics point by point, each solution the next one's starting
    guess: a bounded nonlinear least-squares fit (scipy's trust-region
    reflective) of the task point's position and the gripper's orientation,
    with every joint kept ``margin`` rad inside its limits, and a small pull
    towards the previous solution so the arm moves continuously; the robot
    must also keep ``clearance`` from every body in ``obstacles``. The first
    point is tried from ``start``, then from :data:`ROBOT_START_GUESSES`; the
    best attempt is returned. The robot is left as it was.

    Parameters
    ----------
    robot : Baxter
    points : ndarray, shape (K, 3)
        The path, m, base frame (e.g. :func:`dressing_path`).
    orientation : ndarray, shape (4,)
        Gripper orientation, quaternion xyzw, base frame.
    offset : ndarray, shape (3,)
        The task point in the gripper frame, m.
    margin : float
        Distance kept from every joint limit, rad.
    obstacles : tuple of int
        pybullet bodies the robot must not come near (e.g. the user's torso
        and arm: :attr:`SimulatedUser.torso`, :attr:`SimulatedUser.arm`).
    clearance : float
        Smallest distance allowed between the robot and an obstacle, m.
    start : ndarray, shape (7,), optional
        First guess at the first point, rad.
    arm : str
    position_tolerance, orientation_tolerance : float
        A point counts as reached within these, m and rad.
    largest_step : float
        Largest joint change between consecutive points, rad; a larger one
        (a jump to another solution branch) counts as a failure.

    Returns
    -------
    PathFollowing
    """
    points = np.asarray(points, float)
    target_rotation = quat_to_matrix(np.asarray(orientation, float))
    lower, upper = robot.joint_limits(arm)
    lower, upper = lower + margin, upper - margin
    saved = robot.joint_positions(arm)
    guesses = ([] if start is None else [np.asarray(start, float)]) + list(ROBOT_START_GUESSES)
    best: PathFollowing | None = None
    try:
        for guess in guesses:
            result = _follow_from(robot, arm, points, target_rotation, offset, lower, upper, guess,
                                  position_tolerance, orientation_tolerance, largest_step, obstacles, clearance)
            result = replace(result, joint_margin=_margin(result.joint_positions, lower - margin, upper + margin))
            if best is None or len(result.joint_positions) > len(best.joint_positions):
                best = result
            if best.reached:
                break
    finally:
        robot.reset_arm(arm, saved)
    return best


def check_dressing_path(robot: Baxter, user: SimulatedUser, spacing: float = 0.02, **options) -> PathFollowing:
    """Whether Baxter can follow ``user``'s current dressing path (:func:`dressing_path` of its true posture).

    :func:`follow_path` with the user's torso and arm as obstacles; ``options``
    go to :func:`follow_path` (orientation, offset, margin, clearance, ...).
    """
    options.setdefault("obstacles", (user.torso, user.arm))
    return follow_path(robot, dressing_path(user.posture(), spacing), **options)


def _margin(q: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> float:
    if len(q) == 0:
        return float("nan")
    return float(np.min(np.minimum(q - lower, upper - q)))


ORIENTATION_WEIGHT = 0.3
"""Weight of the orientation error against the position error in the fit, m/rad."""

CENTRING_WEIGHT = 1e-3
"""Weight of a pull of each joint towards the middle of its range in the fit,
m per half-range: it spends the arm's redundancy on staying away from limits."""


def _follow_from(robot, arm, points, target_rotation, offset, lower, upper, guess, position_tolerance,
                 orientation_tolerance, largest_step, obstacles, clearance) -> PathFollowing:
    q = np.clip(guess, lower, upper)
    solutions: list[np.ndarray] = []
    position_error = orientation_error = largest = 0.0
    nearest = math.inf
    for k, point in enumerate(points):
        pull = 1e-4 if k == 0 else 1e-2
        previous = q.copy()
        fun, jac = _pose_residual(robot, arm, point, target_rotation, offset, previous, pull,
                                  0.5 * (lower + upper), 0.5 * (upper - lower), CENTRING_WEIGHT)
        fit = least_squares(fun, q, jac=jac, bounds=(lower, upper), method="trf", xtol=1e-12, ftol=1e-12,
                            gtol=1e-12, max_nfev=200 if k == 0 else 50)
        residual = fun(fit.x)
        e_pos = float(np.linalg.norm(residual[:3]))
        e_rot = float(np.linalg.norm(residual[3:6]) / ORIENTATION_WEIGHT)
        step = float(np.max(np.abs(fit.x - previous))) if k > 0 else 0.0
        if e_pos > position_tolerance or e_rot > orientation_tolerance or step > largest_step:
            break
        distance = _distance_to(robot, fit.x, arm, obstacles, clearance)
        if distance < clearance:
            break
        q = fit.x
        solutions.append(q.copy())
        position_error, orientation_error = max(position_error, e_pos), max(orientation_error, e_rot)
        largest, nearest = max(largest, step), min(nearest, distance)
    return PathFollowing(points=points, joint_positions=np.array(solutions).reshape(-1, 7),
                         reached=len(solutions) == len(points), position_error=position_error,
                         orientation_error=orientation_error, joint_margin=float("nan"), largest_joint_step=largest,
                         clearance=nearest)


CLEARANCE_HORIZON = 0.2
"""Distances to obstacles beyond this are reported as this, m (pybullet's closest-point query range)."""


def _distance_to(robot: Baxter, q: np.ndarray, arm: str, obstacles: tuple[int, ...], clearance: float) -> float:
    """Smallest distance (m) between the robot at ``q`` and the ``obstacles`` bodies, capped at the horizon."""
    if not obstacles:
        return math.inf
    robot.reset_arm(arm, q)
    horizon = max(CLEARANCE_HORIZON, clearance)
    nearest = horizon
    for body in obstacles:
        for contact in pb.getClosestPoints(robot.body, body, horizon, physicsClientId=robot.client):
            nearest = min(nearest, contact[8])
    return nearest


def _pose_residual(robot, arm, point, target_rotation, offset, previous, pull, centre, half_range,
                   centring) -> tuple[Callable, Callable]:
    def fun(q):
        robot.reset_arm(arm, q)
        position, orientation = robot.task_pose(arm, offset)
        return np.concatenate([point - position,
                               ORIENTATION_WEIGHT * _rotation_error(quat_to_matrix(orientation), target_rotation),
                               pull * (q - previous), centring * (q - centre) / half_range])

    def jac(q):
        robot.reset_arm(arm, q)
        J = robot.jacobian(arm, offset)
        return np.vstack([-J[:3], -ORIENTATION_WEIGHT * J[3:], pull * np.eye(7), np.diag(centring / half_range)])

    return fun, jac


def _rotation_error(current: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Small-angle rotation vector (3,) rad taking ``current`` to ``target`` (both (3, 3), base frame)."""
    E = target @ current.T
    return 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
