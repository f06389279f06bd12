"""Path 2: the same corners as a pybullet multibody, driven quasi-statically through the travels.

The axle's URDF (:mod:`urdf_gen.car`) is a tree; its loops are closed by point-to-point
constraints (``JOINT_POINT2POINT``: the upper ball joint, the tie rod's outer ball joint, the
pushrod on the bell crank, the drop link on the bar arm, and the pad on the wheel centre). There
is no gravity and no spring: the only actuators are the vertical pads under the wheel centres
and the rack, each a position servo. For every step of a sweep the servos get new targets and
the simulation runs until the pose stops moving (:class:`RigSettings`); then the state is read.

What is read, and from where (link centre-of-mass frames, ``getLinkState(...)[0:2]`` with
forward kinematics: the URDF-frame entries ``[4:6]`` come through pybullet's single-precision
inertial offsets and carry errors of tens of nanometres, measured):

* the upright's pose: wheel centre, spin axis, the ball joints (the upright's own points);
* the coilover length from the bell crank's pose; the bell crank's and bar arm's joint angles;
* the wheel travel as the upright's wheel-centre rise (not the pad's: the pad's own closure gap
  stays out of the measurement) and the rack's joint position;
* every closure's gap: the distance between the two links' copies of the joint point.

Nothing here knows the constraint solver: the multibody never sees its answer. Rates (motion
ratio, instant centres, anti angles) come from differentiating the sweep's own poses
(:func:`cornering.car.metrics.with_sweep_rates`).

Constraint drift: pybullet corrects a closure's position error by a Baumgarte term, a fraction
``erp`` per step, through ``numSolverIterations`` of its sequential-impulse solver. At rest the
correction has nothing to fight, so the gaps decay toward round-off; a moving mechanism keeps a
gap of order (speed·dt). The sweep therefore waits for rest; :class:`RigRead` reports the gaps
and the residual motion of every read.
"""

from __future__ import annotations

import contextlib
import math
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .metrics import CornerPose
from .model import Car

__all__ = ["RigSettings", "RigRead", "AxleRig", "MultibodySweep", "run_sweep", "CLOSURE_ROWS"]

#: The loops closed by constraints (:func:`urdf_gen.car.axle_urdf`'s and ``car_urdf``'s
#: closures, without the corner's suffix) → the rows of :mod:`cornering.car.kinematics`' Φ
#: each corresponds to: how a measured gap is handed to the constraint solver as an offset.
CLOSURE_ROWS = {"uca": (3, 4, 5), "tie_rod": (6,), "pushrod": (8,), "drop_link": (9,)}


@dataclass(frozen=True)
class RigSettings:
    """Engine and drive settings of the quasi-static rig (SI).

    Attributes
    ----------
    dt : float
        Time step [s].
    erp : float
        Error reduction parameter: the fraction of a closure's position error corrected per
        step (global ``erp`` and each constraint's own).
    solver_iterations : int
        ``numSolverIterations`` of pybullet's constraint solver.
    residual_threshold : float
        ``solverResidualThreshold``: the solver stops iterating below it.
    servo_position_gain, servo_velocity_gain, servo_force : float
        The pads' and the rack's position servos (pybullet POSITION_CONTROL) [-, -, N].
    damping : float
        Linear and angular damping of every moving link [1/s], which takes the motion out
        between reads.
    chunk : int
        Steps between two reads while settling.
    settle_motion : float
        Settled when no tracked point moved more than this over the last chunk [m].
    settle_gap : float
        … and no closure gap exceeds this [m].
    max_steps : int
        Steps allowed per sweep point before the read is taken anyway (marked not settled).
    """

    dt: float = 1.0e-2
    erp: float = 0.8
    solver_iterations: int = 30
    residual_threshold: float = 1.0e-14
    servo_position_gain: float = 0.5
    servo_velocity_gain: float = 1.0
    servo_force: float = 1.0e5
    damping: float = 20.0
    chunk: int = 10
    settle_motion: float = 1.0e-10
    settle_gap: float = 1.0e-9
    max_steps: int = 4000

    def describe(self) -> str:
        """One line for reports."""
        return (f"dt {self.dt * 1e3:g} ms, erp {self.erp:g} (global and per constraint), "
                f"{self.solver_iterations} solver iterations, residual threshold "
                f"{self.residual_threshold:g}, servo gains {self.servo_position_gain:g}/"
                f"{self.servo_velocity_gain:g}, link damping {self.damping:g}/s; settled when "
                f"no point moves more than {self.settle_motion * 1e9:g} nm in {self.chunk} steps "
                f"and no gap exceeds {self.settle_gap * 1e9:g} nm (at most {self.max_steps} steps)")


@dataclass
class RigRead:
    """One read of the rig: per side, the pose quantities; the gaps; the settling record."""

    travel: dict                  #: side → measured wheel travel [m]
    rack: float                   #: measured rack travel [m]
    wheel_center: dict
    rotation: dict                #: side → upright rotation from design (3, 3)
    lca_outer: dict
    uca_outer: dict
    pushrod_outboard: dict
    damper_length: dict
    bell_crank_angle: dict        #: σ-signed [rad]
    arb_arm_angle: dict           #: σ-signed [rad]
    gaps: dict                    #: closure name → gap [m]
    steps: int
    motion: float                 #: largest point motion over the last chunk [m]
    settled: bool


@contextlib.contextmanager
def _quiet_fds():
    """Silence pybullet's C-level prints (load warnings, the build banner) on fds 1 and 2."""
    saved = []
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
    except OSError:
        yield
        return
    try:
        for fd in (1, 2):
            try:
                saved.append((fd, os.dup(fd)))
                os.dup2(devnull, fd)
            except OSError:
                pass
        yield
    finally:
        for fd, copy in saved:
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


class PybulletModel:
    """A URDF loaded into its own pybullet client: ``pb``, ``client``, ``body``, ``index``.

    The car's two pybullet models (the axle rig here, the whole car in
    :mod:`cornering.car.simulation`) share the loading, the freeing of the joints, the loop
    closures and the disconnect; use as a context manager, or call :meth:`close`.
    """

    def _load(self, pb, text: str, name: str, mode: int, fixed_base: bool = False) -> None:
        from pybullet_utils.bullet_client import BulletClient
        self.pb = pb
        with tempfile.TemporaryDirectory(prefix="cornering-car-") as tmp:
            path = Path(tmp) / f"{name}.urdf"
            path.write_text(text)
            with _quiet_fds():
                self.client = BulletClient(mode)
                self.body = self.client.loadURDF(
                    str(path), useFixedBase=fixed_base,
                    flags=pb.URDF_USE_INERTIA_FROM_FILE | pb.URDF_MAINTAIN_LINK_ORDER)

    def _free_joints(self, damping: float) -> None:
        """``self.index`` (link name → joint index); every joint's motor off, link damping set."""
        pb, c = self.pb, self.client
        self.index = {}
        for j in range(c.getNumJoints(self.body)):
            info = c.getJointInfo(self.body, j)
            self.index[info[12].decode()] = j
            if info[2] == pb.JOINT_SPHERICAL:
                c.setJointMotorControlMultiDof(self.body, j, pb.POSITION_CONTROL,
                                               targetPosition=[0, 0, 0, 1], positionGain=0,
                                               velocityGain=0, force=[0, 0, 0])
            else:
                c.setJointMotorControl2(self.body, j, pb.VELOCITY_CONTROL, force=0.0)
            c.changeDynamics(self.body, j, linearDamping=damping, angularDamping=damping,
                             jointDamping=0.0)

    def _close_loops(self, layout, max_force: float, erp: float) -> list:
        """A point-to-point constraint for each of ``layout.closures``: [(closure, id)]."""
        pb, c = self.pb, self.client
        out = []
        for cl in layout.closures:
            a, b = self.index[cl.link_a], self.index[cl.link_b]
            where = np.array(cl.where)
            cid = c.createConstraint(self.body, a, self.body, b, pb.JOINT_POINT2POINT,
                                     [0, 0, 0], list(where - layout.coms[cl.link_a]),
                                     list(where - layout.coms[cl.link_b]))
            c.changeConstraint(cid, maxForce=max_force, erp=erp)
            out.append((cl, cid))
        return out

    def close(self) -> None:
        """Disconnect from pybullet."""
        client = getattr(self, "client", None)
        if client is not None:
            with contextlib.suppress(Exception):
                client.disconnect()
            self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class AxleRig(PybulletModel):
    """One axle in pybullet, ready to be moved (use as a context manager, or call close()).

    Parameters
    ----------
    car : Car
    axle : str
        ``"front"`` or ``"rear"``.
    settings : RigSettings, optional
    """

    def __init__(self, car: Car, axle: str, settings: RigSettings | None = None):
        import pybullet as pb
        from urdf_gen.car import axle_urdf

        self.car = car
        self.axle = car.axle(axle)
        self.settings = settings or RigSettings()
        text, self.layout = axle_urdf(car, axle)
        self._load(pb, text, f"{car.key}_{axle}", pb.DIRECT, fixed_base=True)
        try:
            self._configure()
        except Exception:
            self.close()
            raise

    # ---- set-up --------------------------------------------------------------------------
    def _configure(self) -> None:
        c, s = self.client, self.settings
        c.setGravity(0.0, 0.0, 0.0)
        c.setTimeStep(s.dt)
        c.setPhysicsEngineParameter(numSolverIterations=s.solver_iterations, erp=s.erp,
                                    contactERP=s.erp, frictionERP=s.erp,
                                    solverResidualThreshold=s.residual_threshold)
        self._free_joints(s.damping)
        c.changeDynamics(self.body, -1, maxJointVelocity=1000.0)
        lay = self.layout
        for name, j in self.index.items():
            mass = c.getDynamicsInfo(self.body, j)[0]
            if mass <= 0.0:
                raise RuntimeError(f"pybullet loaded link {name!r} without mass")
        self.closures = self._close_loops(lay, s.servo_force * 10, s.erp)
        self.track_points = {}
        for side in ("left", "right"):
            corner = self.axle.corner(side)
            self.track_points[side] = {k: np.array(corner.points[k], dtype=float)
                                       for k in ("wheel_center", "lca_outer", "uca_outer",
                                                 "tierod_outer")}

    # ---- state ---------------------------------------------------------------------------
    def _frames(self) -> dict:
        """Every link's centre-of-mass frame now: name → (position, rotation matrix)."""
        c = self.client
        names = list(self.index)
        states = c.getLinkStates(self.body, [self.index[n] for n in names],
                                 computeForwardKinematics=1)
        out = {}
        for n, st in zip(names, states):
            out[n] = (np.array(st[0]), np.array(c.getMatrixFromQuaternion(st[1])).reshape(3, 3))
        return out

    def _point(self, frames: dict, link: str, point) -> np.ndarray:
        com, R = frames[link]
        return com + R @ (np.asarray(point) - self.layout.coms[link])

    def gaps(self, frames: dict | None = None) -> dict:
        """Closure name → gap between the two links' copies of the joint point [m]."""
        frames = frames or self._frames()
        return {cl.name: float(np.linalg.norm(self._point(frames, cl.link_a, cl.where)
                                              - self._point(frames, cl.link_b, cl.where)))
                for cl, _ in self.closures}

    def _tracked(self, frames: dict) -> np.ndarray:
        return np.array([self._point(frames, "upright_" + side, p)
                         for side in ("left", "right")
                         for p in self.track_points[side].values()])

    def read(self, steps: int = 0, motion: float = math.nan, settled: bool = False) -> RigRead:
        """Read the pose, the gaps and the joint positions now."""
        c, lay = self.client, self.layout
        frames = self._frames()
        out = {k: {} for k in ("travel", "wheel_center", "rotation", "lca_outer", "uca_outer",
                               "pushrod_outboard", "damper_length", "bell_crank_angle",
                               "arb_arm_angle")}
        for side in ("left", "right"):
            corner = self.axle.corner(side)
            p = corner.points
            up = "upright_" + side
            R = frames[up][1]
            rel = lambda k: self._point(frames, up, p[k])  # noqa: E731
            wc = rel("wheel_center")
            out["wheel_center"][side] = wc
            out["rotation"][side] = R
            out["lca_outer"][side] = rel("lca_outer")
            out["uca_outer"][side] = rel("uca_outer")
            out["travel"][side] = float(wc[2] - p["wheel_center"][2])
            out["pushrod_outboard"][side] = self._point(frames, "pushrod_" + side,
                                                        p["prod_outboard"])
            D = self._point(frames, "bell_crank_" + side, p["damper_outboard"])
            out["damper_length"][side] = float(np.linalg.norm(D - np.asarray(p["damper_inboard"])))
            sg = lay.sign[side]
            out["bell_crank_angle"][side] = sg * c.getJointState(
                self.body, self.index[lay.revolute[(side, "bell_crank")]])[0]
            out["arb_arm_angle"][side] = sg * c.getJointState(
                self.body, self.index[lay.revolute[(side, "arb_arm")]])[0]
        rack = (c.getJointState(self.body, self.index[lay.rack])[0] if lay.rack else 0.0)
        return RigRead(rack=float(rack), gaps=self.gaps(frames), steps=steps, motion=motion,
                       settled=settled, **out)

    # ---- drive ---------------------------------------------------------------------------
    def move(self, travel_left: float, travel_right: float, rack: float = 0.0) -> RigRead:
        """Servo the pads (wheel-centre travel [m]) and the rack [m]; settle; read."""
        pb, c, s, lay = self.pb, self.client, self.settings, self.layout
        if rack and not lay.rack:
            raise ValueError(f"the {self.axle.name} axle has no rack")
        for side, z in (("left", travel_left), ("right", travel_right)):
            c.setJointMotorControl2(self.body, self.index[lay.pads[side]], pb.POSITION_CONTROL,
                                    targetPosition=float(z), force=s.servo_force,
                                    positionGain=s.servo_position_gain,
                                    velocityGain=s.servo_velocity_gain)
        if lay.rack:
            c.setJointMotorControl2(self.body, self.index[lay.rack], pb.POSITION_CONTROL,
                                    targetPosition=float(rack), force=s.servo_force,
                                    positionGain=s.servo_position_gain,
                                    velocityGain=s.servo_velocity_gain)
        prev = self._tracked(self._frames())
        steps, motion, settled = 0, math.inf, False
        while steps < s.max_steps:
            for _ in range(s.chunk):
                c.stepSimulation()
            steps += s.chunk
            frames = self._frames()
            now = self._tracked(frames)
            motion = float(np.abs(now - prev).max())
            prev = now
            if motion < s.settle_motion and max(self.gaps(frames).values()) < s.settle_gap:
                settled = True
                break
        return self.read(steps, motion, settled)


@dataclass
class MultibodySweep:
    """A sweep of one axle in the multibody: the reads and each side's poses (rates by FD)."""

    axle: str
    kind: str
    reads: list
    poses: dict                   #: side → CornerPose (rates from the sweep, if it has travel)
    settings: RigSettings
    notes: list = field(default_factory=list)

    @property
    def max_gap(self) -> float:
        """Largest closure gap over the sweep [m]."""
        return max(max(r.gaps.values()) for r in self.reads)

    def gap_series(self, closure: str) -> np.ndarray:
        """One closure's gap at every read [m]."""
        return np.array([r.gaps[closure] for r in self.reads])

    @property
    def settled(self) -> bool:
        """Every read settled."""
        return all(r.settled for r in self.reads)

    @property
    def max_motion(self) -> float:
        """Largest residual motion over a settling chunk at a read [m]."""
        return max(r.motion for r in self.reads)

    @property
    def steps(self) -> int:
        """Simulation steps in total."""
        return sum(r.steps for r in self.reads)


def run_sweep(car: Car, axle: str, kind: str, travel_left, travel_right, rack,
              settings: RigSettings | None = None, rig: AxleRig | None = None) -> MultibodySweep:
    """Drive one axle through a sweep and read it at every point.

    Parameters
    ----------
    kind : str
        A label (``"parallel"``, ``"roll"``, ``"steer"``).
    travel_left, travel_right, rack : array_like
        Targets per sweep point [m] (broadcast together), in the order driven. The rig starts
        from design and moves to each point in turn.
    rig : AxleRig, optional
        Reuse an open rig (it is moved from where it is); otherwise one is opened and closed.
    """
    from .metrics import with_sweep_rates
    tl, tr, rk = np.broadcast_arrays(np.atleast_1d(np.asarray(travel_left, dtype=float)),
                                     np.atleast_1d(np.asarray(travel_right, dtype=float)),
                                     np.atleast_1d(np.asarray(rack, dtype=float)))
    own = rig is None
    rig = rig or AxleRig(car, axle, settings)
    try:
        reads = [rig.move(a, b, r) for a, b, r in zip(tl, tr, rk)]
    finally:
        if own:
            rig.close()
    ax = car.axle(axle)
    poses = {}
    for side in ("left", "right"):
        pose = CornerPose(
            corner=ax.corner(side),
            travel=np.array([r.travel[side] for r in reads]), rack=np.array([r.rack for r in reads]),
            wheel_center=np.array([r.wheel_center[side] for r in reads]),
            spin_axis=np.array([r.rotation[side] @ ax.corner(side).spin_axis for r in reads]),
            lca_outer=np.array([r.lca_outer[side] for r in reads]),
            uca_outer=np.array([r.uca_outer[side] for r in reads]),
            pushrod_outboard=np.array([r.pushrod_outboard[side] for r in reads]),
            damper_length=np.array([r.damper_length[side] for r in reads]),
            bell_crank_angle=np.array([r.bell_crank_angle[side] for r in reads]),
            arb_arm_angle=np.array([r.arb_arm_angle[side] for r in reads]),
            rotation=np.array([r.rotation[side] for r in reads]))
        if np.ptp(pose.travel) > 1e-4 and len(reads) >= 3:
            pose = with_sweep_rates(pose)
        poses[side] = pose
    return MultibodySweep(axle, kind, reads, poses, rig.settings)
