//! The part of ODE 0.16's C API (Debian's `libode-dev`, double precision) the ODE engine uses,
//! and a safe owner of one ODE world around it. Every `unsafe` of the ODE engine is in this
//! module (the declarations in `sys.rs`).
//!
//! [`OdeWorld`] owns an ODE world, its collision space (which owns every geom: ODE's default
//! space cleanup) and the contact joint group; it frees them in that order when dropped. Bodies,
//! geoms and joints are handles ([`Body`], [`Geom`], [`Joint`]) that only an [`OdeWorld`] makes
//! and that are never destroyed before it, so each method that takes one works on a live object
//! of that world. ODE is initialised once per process ([`init`]) and never closed: tests build
//! worlds from many threads, and `dCloseODE` would pull the library from under them.

use std::cell::UnsafeCell;
use std::ffi::{c_int, c_ulong, c_void};
use std::marker::PhantomData;

mod sys;

use sys::*;

/// Why ODE could not be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum InitError {
    /// The library is not the double-precision build this binding is written for.
    NotDouble,
    /// `dInitODE2` or the thread's data allocation failed.
    Failed,
}

/// Initialises ODE once per process (never closed) and allocates ODE's data for the calling
/// thread, which every thread that calls ODE needs (a no-op when it has it already).
pub(super) fn init() -> Result<(), InitError> {
    static INIT: std::sync::OnceLock<Result<(), InitError>> = std::sync::OnceLock::new();
    let process = *INIT.get_or_init(|| {
        // SAFETY: the first ODE call of the process, made once (OnceLock); the token is a
        // NUL-terminated string that ODE only reads.
        unsafe {
            if dInitODE2(0) == 0 {
                return Err(InitError::Failed);
            }
            if dCheckConfiguration(c"ODE_double_precision".as_ptr()) == 0 {
                return Err(InitError::NotDouble);
            }
        }
        Ok(())
    });
    process?;
    // SAFETY: ODE is initialised (above); the call only allocates this thread's data.
    if unsafe { dAllocateODEDataForThread(ALLOCATE_MASK_ALL) } == 0 {
        return Err(InitError::Failed);
    }
    Ok(())
}

/// A rigid body of an [`OdeWorld`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Body(BodyId);

/// A geom of an [`OdeWorld`]'s space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Geom(GeomId);

/// A hinge of an [`OdeWorld`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Joint(JointId);

/// An angular motor of an [`OdeWorld`] and its feedback slot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Motor {
    joint: JointId,
    slot: usize,
}

// SAFETY: a handle is an address, usable only through the `OdeWorld` that made it (every method
// that takes one is on the world), so sending it sends nothing the world does not guard.
unsafe impl Send for Body {}
// SAFETY: as for `Body`.
unsafe impl Send for Geom {}
// SAFETY: as for `Body`.
unsafe impl Send for Joint {}
// SAFETY: as for `Body`.
unsafe impl Send for Motor {}

/// The mass of a rigid body as ODE keeps it (about the body's origin).
#[derive(Clone, Copy)]
pub(super) struct MassProperties(Mass);

impl MassProperties {
    /// No mass.
    pub(super) fn zero() -> MassProperties {
        let mut m = Mass {
            mass: 0.0,
            c: [0.0; 4],
            i: [0.0; 12],
        };
        // SAFETY: `m` is a valid dMass to write.
        unsafe { dMassSetZero(&mut m) };
        MassProperties(m)
    }

    /// Adds a uniform box of `mass` (kg) and full sides `sides` (m), its centre at `centre` and
    /// its axes turned by the row-major rotation `rotation` in the body's frame.
    pub(super) fn add_box(
        &mut self,
        mass: f64,
        sides: [f64; 3],
        centre: [f64; 3],
        rotation: &[f64; 12],
    ) {
        let mut b = MassProperties::zero().0;
        // SAFETY: `b` and `self.0` are valid dMass values; `rotation` is a dMatrix3 (12 reals).
        unsafe {
            dMassSetBoxTotal(&mut b, mass, sides[0], sides[1], sides[2]);
            dMassRotate(&mut b, rotation.as_ptr());
            dMassTranslate(&mut b, centre[0], centre[1], centre[2]);
            dMassAdd(&mut self.0, &b);
        }
    }

    /// The centre of mass in the body's frame, m.
    pub(super) fn centre(&self) -> [f64; 3] {
        [self.0.c[0], self.0.c[1], self.0.c[2]]
    }

    /// The same mass moved so that its centre of mass is the origin (ODE's bodies want it there).
    pub(super) fn centred(mut self) -> MassProperties {
        let c = self.centre();
        // SAFETY: `self.0` is a valid dMass.
        unsafe { dMassTranslate(&mut self.0, -c[0], -c[1], -c[2]) };
        self.0.c = [0.0; 4];
        self
    }
}

/// The surface of every contact: ODE's friction pyramid with `mu` a Coulomb coefficient
/// (`dContactApprox1`) and soft contacts (`erp`, `cfm`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Surface {
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Error reduction of a contact's penetration per step.
    pub erp: f64,
    /// Constraint force mixing, m/(N s).
    pub cfm: f64,
}

/// Most contact points between two geoms per step.
const MAX_CONTACTS: usize = 8;

/// What the collision callback needs.
struct CollideContext {
    world: WorldId,
    group: JointGroupId,
    surface: Surface,
}

/// One ODE world with its collision space and contact joints.
pub(super) struct OdeWorld {
    world: WorldId,
    space: SpaceId,
    contacts: JointGroupId,
    heightfields: Vec<HeightfieldDataId>,
    /// The state of ODE's random generator for this world's next QuickStep (see `step`).
    seed: c_ulong,
    /// Where ODE writes each motor's constraint torque at every step (boxed: ODE keeps their
    /// addresses; freed after the world, see Drop).
    #[allow(clippy::vec_box)] // the boxes keep the slots in place when the Vec grows
    feedback: Vec<Box<UnsafeCell<Feedback>>>,
    /// The handles are raw pointers: not Sync, moved between threads only with the world.
    _not_sync: PhantomData<*mut ()>,
}

// SAFETY: an ODE world is not tied to the thread that made it: its objects are plain heap data,
// used by one thread at a time through `&mut self` (or `&self` for reads that change nothing);
// every entry point that steps or collides first allocates ODE's data for the calling thread
// (`init`). Nothing else shares the world's objects.
unsafe impl Send for OdeWorld {}

impl OdeWorld {
    /// An empty world under `gravity` (m/s^2) with `iterations` QuickStep iterations, its joints'
    /// error reduction `erp` and constraint mixing `cfm`, and an empty simple space (pairs tested
    /// in insertion order: deterministic).
    pub(super) fn new(gravity: [f64; 3], iterations: u32, erp: f64, cfm: f64) -> OdeWorld {
        // SAFETY: ODE is initialised (the engine calls `init` before building); the new objects
        // belong to the returned value, which frees them in Drop.
        unsafe {
            let world = dWorldCreate();
            dWorldSetGravity(world, gravity[0], gravity[1], gravity[2]);
            dWorldSetERP(world, erp);
            dWorldSetCFM(world, cfm);
            dWorldSetQuickStepNumIterations(world, iterations.min(c_int::MAX as u32) as c_int);
            OdeWorld {
                world,
                space: dSimpleSpaceCreate(std::ptr::null_mut()),
                contacts: dJointGroupCreate(0),
                heightfields: Vec::new(),
                feedback: Vec::new(),
                seed: 0,
                _not_sync: PhantomData,
            }
        }
    }

    /// Gravity, m/s^2.
    pub(super) fn set_gravity(&mut self, g: [f64; 3]) {
        // SAFETY: the world is live.
        unsafe { dWorldSetGravity(self.world, g[0], g[1], g[2]) };
    }

    /// A dynamic body at `position` (m) turned by the unit quaternion `q` (w, x, y, z), of
    /// `mass` (centred on the body's origin: [`MassProperties::centred`]).
    pub(super) fn body(&mut self, position: [f64; 3], q: [f64; 4], mass: &MassProperties) -> Body {
        // SAFETY: the world is live; `q` holds 4 reals; the mass is centred at the origin, as
        // dBodySetMass requires.
        unsafe {
            let b = dBodyCreate(self.world);
            dBodySetPosition(b, position[0], position[1], position[2]);
            dBodySetQuaternion(b, q.as_ptr());
            dBodySetMass(b, &mass.0);
            Body(b)
        }
    }

    /// Makes a body kinematic: held where it is, moved by nothing (a fixed root).
    pub(super) fn hold(&mut self, body: Body) {
        // SAFETY: `body` belongs to this live world.
        unsafe { dBodySetKinematic(body.0) };
    }

    /// Position (m) and orientation (w, x, y, z) of a body.
    pub(super) fn body_pose(&self, body: Body) -> ([f64; 3], [f64; 4]) {
        // SAFETY: `body` belongs to this live world; ODE returns pointers to its 3 (padded to
        // 4) position and 4 quaternion reals, read at once.
        unsafe {
            let p = std::slice::from_raw_parts(dBodyGetPosition(body.0), 3);
            let q = std::slice::from_raw_parts(dBodyGetQuaternion(body.0), 4);
            ([p[0], p[1], p[2]], [q[0], q[1], q[2], q[3]])
        }
    }

    /// A box of full sides `sides` (m) on `body`, its centre at `offset` (m) and turned by `q`
    /// (w, x, y, z) in the body's frame.
    pub(super) fn box_on(&mut self, body: Body, sides: [f64; 3], offset: [f64; 3], q: [f64; 4]) {
        // SAFETY: the space and `body` are live; the geom belongs to the space.
        unsafe {
            let g = dCreateBox(self.space, sides[0], sides[1], sides[2]);
            dGeomSetBody(g, body.0);
            dGeomSetOffsetPosition(g, offset[0], offset[1], offset[2]);
            dGeomSetOffsetQuaternion(g, q.as_ptr());
        }
    }

    /// A fixed box of full sides `sides` (m) centred at `centre` (m), axis-aligned.
    pub(super) fn fixed_box(&mut self, sides: [f64; 3], centre: [f64; 3]) -> Geom {
        // SAFETY: the space is live; the geom belongs to it.
        unsafe {
            let g = dCreateBox(self.space, sides[0], sides[1], sides[2]);
            dGeomSetPosition(g, centre[0], centre[1], centre[2]);
            Geom(g)
        }
    }

    /// The fixed half-space below `z = height` (m).
    pub(super) fn floor(&mut self, height: f64) -> Geom {
        // SAFETY: the space is live; the plane belongs to it.
        Geom(unsafe { dCreatePlane(self.space, 0.0, 0.0, 1.0, height) })
    }

    /// A fixed height field: `heights[x + z * samples]` over a square of side `extent` (m) in
    /// its local `x`-`z` plane (centred, heights along local `+y`), `thickness` (m) below its
    /// lowest sample, placed at `position` turned by `q` (w, x, y, z).
    pub(super) fn heightfield(
        &mut self,
        heights: &[f64],
        samples: usize,
        extent: f64,
        thickness: f64,
        position: [f64; 3],
        q: [f64; 4],
    ) -> Geom {
        assert_eq!(heights.len(), samples * samples, "a square grid of heights");
        let n = c_int::try_from(samples).expect("a height field of fewer than 2^31 samples");
        // SAFETY: the space is live; ODE copies the heights (copy = 1) before this returns; the
        // data object is freed in Drop after the space (which owns the geom) is gone.
        unsafe {
            let data = dGeomHeightfieldDataCreate();
            self.heightfields.push(data);
            dGeomHeightfieldDataBuildDouble(
                data,
                heights.as_ptr(),
                1,
                extent,
                extent,
                n,
                n,
                1.0,
                0.0,
                thickness,
                0,
            );
            let g = dCreateHeightfield(self.space, data, 1);
            dGeomSetPosition(g, position[0], position[1], position[2]);
            dGeomSetQuaternion(g, q.as_ptr());
            Geom(g)
        }
    }

    /// A hinge joining `body1` to `body2` at `anchor` (m) about `axis` (world), limited to
    /// `[-limit, limit]` (rad), whose angle is zero when body 1 has the orientation `zero`
    /// (w, x, y, z; its present one turned about the axis).
    ///
    /// (`dJointSetHingeAxisOffset` would take the angle, but turns the relative rotation about
    /// the world axis as if it were body 1's: wrong for a hinge not along a world axis. So body
    /// 1 is turned to its zero while ODE takes the relative rotation, then turned back.)
    pub(super) fn hinge(
        &mut self,
        body1: Body,
        body2: Body,
        anchor: [f64; 3],
        axis: [f64; 3],
        zero: [f64; 4],
        limit: f64,
    ) -> Joint {
        // SAFETY: the world and both bodies are live; the joint belongs to the world; the
        // quaternions hold 4 reals (the present one copied before it is overwritten).
        unsafe {
            let j = dJointCreateHinge(self.world, std::ptr::null_mut());
            dJointAttach(j, body1.0, body2.0);
            dJointSetHingeAnchor(j, anchor[0], anchor[1], anchor[2]);
            let q = std::slice::from_raw_parts(dBodyGetQuaternion(body1.0), 4);
            let present = [q[0], q[1], q[2], q[3]];
            dBodySetQuaternion(body1.0, zero.as_ptr());
            dJointSetHingeAxis(j, axis[0], axis[1], axis[2]);
            dBodySetQuaternion(body1.0, present.as_ptr());
            dJointSetHingeParam(j, PARAM_LO_STOP, -limit);
            dJointSetHingeParam(j, PARAM_HI_STOP, limit);
            Joint(j)
        }
    }

    /// A hinge's angle (rad) and rate (rad/s): body 1 relative to body 2 about its axis.
    pub(super) fn hinge_state(&self, hinge: Joint) -> (f64, f64) {
        // SAFETY: `hinge` is a hinge of this live world.
        unsafe {
            (
                dJointGetHingeAngle(hinge.0),
                dJointGetHingeAngleRate(hinge.0),
            )
        }
    }

    /// An angular motor about `axis` (world, fixed in `body1`) between `body1` and `body2`.
    /// It applies nothing until [`set_motor`](Self::set_motor) gives it a torque bound.
    pub(super) fn motor(&mut self, body1: Body, body2: Body, axis: [f64; 3]) -> Motor {
        let slot = self.feedback.len();
        self.feedback
            .push(Box::new(UnsafeCell::new(Feedback::default())));
        let feedback = self.feedback[slot].get();
        // SAFETY: the world and both bodies are live; the feedback slot is boxed (its address
        // never changes) and freed only after the world (Drop), and Rust reads it only between
        // steps ([`motor_torque`](Self::motor_torque)), when ODE does not write it.
        unsafe {
            let j = dJointCreateAMotor(self.world, std::ptr::null_mut());
            dJointAttach(j, body1.0, body2.0);
            dJointSetAMotorMode(j, AMOTOR_USER);
            dJointSetAMotorNumAxes(j, 1);
            dJointSetAMotorAxis(j, 0, 1, axis[0], axis[1], axis[2]);
            dJointSetFeedback(j, feedback);
            Motor { joint: j, slot }
        }
    }

    /// The torque the motor applied on its body 1 in the last step, N m (world vector; zero
    /// before the first step).
    pub(super) fn motor_torque(&self, motor: Motor) -> [f64; 3] {
        // SAFETY: the slot is live (owned by self); ODE writes it only inside `step`, which
        // needs `&mut self`, so nothing writes it during this read.
        let f = unsafe { *self.feedback[motor.slot].get() };
        [f.t1[0], f.t1[1], f.t1[2]]
    }

    /// The motor's row for the next step: it drives `body1 - body2`'s rate along its axis
    /// towards `velocity` (rad/s) with constraint mixing `cfm` (rad/(N m s): a damper of
    /// `1 / cfm` N m s/rad, solved implicitly), its torque bounded by `max_torque` (N m).
    pub(super) fn set_motor(&mut self, motor: Motor, velocity: f64, cfm: f64, max_torque: f64) {
        // SAFETY: `motor` is an angular motor of this live world.
        unsafe {
            dJointSetAMotorParam(motor.joint, PARAM_VEL, velocity);
            dJointSetAMotorParam(motor.joint, PARAM_CFM, cfm);
            dJointSetAMotorParam(motor.joint, PARAM_FMAX, max_torque);
        }
    }

    /// One QuickStep of `step` s after collision detection with `surface` on every contact;
    /// the contact joints are dropped after it.
    ///
    /// QuickStep reorders the constraint rows at random, from ODE's one generator for the whole
    /// process. Each world keeps its own state of it and steps under a process-wide lock, so
    /// worlds stepped in parallel threads stay deterministic (their QuickSteps take turns; their
    /// collision detection does not).
    pub(super) fn step(&mut self, step: f64, surface: Surface) {
        static QUICKSTEP: std::sync::Mutex<()> = std::sync::Mutex::new(());
        let mut context = CollideContext {
            world: self.world,
            group: self.contacts,
            surface,
        };
        // SAFETY: the space, world and group are live; `context` outlives the call, and the
        // callback only reads it. The generator is only touched under the lock.
        unsafe {
            dSpaceCollide(self.space, (&raw mut context).cast(), near);
            let _turn = QUICKSTEP.lock().unwrap_or_else(|e| e.into_inner());
            dRandSetSeed(self.seed);
            dWorldQuickStep(self.world, step);
            self.seed = dRandGetSeed();
            drop(_turn);
            dJointGroupEmpty(self.contacts);
        }
    }
}

/// ODE's near callback: contact joints for every touching pair, except two geoms of the same
/// body, two fixed geoms and the two bodies a hinge joins.
///
/// # Safety
/// `data` is the `CollideContext` of [`OdeWorld::step`]; `o1`, `o2` geoms of its space.
unsafe extern "C" fn near(data: *mut c_void, o1: GeomId, o2: GeomId) {
    // SAFETY: per the function's contract.
    unsafe {
        let context = &*(data as *const CollideContext);
        let (b1, b2) = (dGeomGetBody(o1), dGeomGetBody(o2));
        if b1 == b2
            || (!b1.is_null()
                && !b2.is_null()
                && dAreConnectedExcluding(b1, b2, JOINT_TYPE_CONTACT) != 0)
        {
            return;
        }
        let mut geoms = [std::mem::zeroed::<ContactGeom>(); MAX_CONTACTS];
        let n = dCollide(
            o1,
            o2,
            MAX_CONTACTS as c_int,
            geoms.as_mut_ptr(),
            std::mem::size_of::<ContactGeom>() as c_int,
        );
        let s = context.surface;
        for g in geoms.iter().take(n.max(0) as usize) {
            let mut surface: SurfaceParameters = std::mem::zeroed();
            surface.mode = CONTACT_APPROX1 | CONTACT_SOFT_ERP | CONTACT_SOFT_CFM;
            surface.mu = s.mu;
            surface.soft_erp = s.erp;
            surface.soft_cfm = s.cfm;
            let contact = Contact {
                surface,
                geom: *g,
                fdir1: [0.0; 4],
            };
            let j = dJointCreateContact(context.world, context.group, &contact);
            dJointAttach(j, b1, b2);
        }
    }
}

impl Drop for OdeWorld {
    fn drop(&mut self) {
        // SAFETY: each object is live and freed once: the contact group, the space with its
        // geoms, then the height field data the geoms referred to, then the world with its
        // bodies and joints (after which nothing writes the feedback slots, dropped with self).
        unsafe {
            dJointGroupDestroy(self.contacts);
            dSpaceDestroy(self.space);
            for &data in &self.heightfields {
                dGeomHeightfieldDataDestroy(data);
            }
            dWorldDestroy(self.world);
        }
    }
}
