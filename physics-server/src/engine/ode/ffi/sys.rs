//! ODE 0.16's C declarations (`ode/*.h` of Debian's `libode-dev`, double precision): the
//! functions, the four `#[repr(C)]` structs and the constants the ODE engine uses. Only
//! [`super`] calls them.

use std::ffi::{c_char, c_int, c_uint, c_ulong, c_void};

/// ODE's real: this binding is for the double-precision build only (`init` checks it).
pub(super) type Real = f64;

#[repr(C)]
pub(super) struct Opaque {
    _private: [u8; 0],
}
pub(super) type WorldId = *mut Opaque;
pub(super) type SpaceId = *mut Opaque;
pub(super) type BodyId = *mut Opaque;
pub(super) type GeomId = *mut Opaque;
pub(super) type JointId = *mut Opaque;
pub(super) type JointGroupId = *mut Opaque;
pub(super) type HeightfieldDataId = *mut Opaque;
pub(super) type NearCallback = unsafe extern "C" fn(data: *mut c_void, o1: GeomId, o2: GeomId);

/// `dMass`.
#[repr(C)]
#[derive(Clone, Copy)]
pub(super) struct Mass {
    pub(super) mass: Real,
    pub(super) c: [Real; 4],
    pub(super) i: [Real; 12],
}

/// `dSurfaceParameters`.
#[repr(C)]
#[derive(Clone, Copy)]
pub(super) struct SurfaceParameters {
    pub(super) mode: c_int,
    pub(super) mu: Real,
    pub(super) mu2: Real,
    pub(super) rho: Real,
    pub(super) rho2: Real,
    pub(super) rho_n: Real,
    pub(super) bounce: Real,
    pub(super) bounce_vel: Real,
    pub(super) soft_erp: Real,
    pub(super) soft_cfm: Real,
    pub(super) motion1: Real,
    pub(super) motion2: Real,
    pub(super) motion_n: Real,
    pub(super) slip1: Real,
    pub(super) slip2: Real,
}

/// `dContactGeom`.
#[repr(C)]
#[derive(Clone, Copy)]
pub(super) struct ContactGeom {
    pub(super) pos: [Real; 4],
    pub(super) normal: [Real; 4],
    pub(super) depth: Real,
    pub(super) g1: GeomId,
    pub(super) g2: GeomId,
    pub(super) side1: c_int,
    pub(super) side2: c_int,
}

/// `dContact`.
#[repr(C)]
#[derive(Clone, Copy)]
pub(super) struct Contact {
    pub(super) surface: SurfaceParameters,
    pub(super) geom: ContactGeom,
    pub(super) fdir1: [Real; 4],
}

/// `dJointFeedback`: the constraint force and torque a joint applied on its two bodies in the
/// last step (N, N m).
#[repr(C)]
#[derive(Clone, Copy, Default)]
pub(super) struct Feedback {
    pub(super) f1: [Real; 4],
    pub(super) t1: [Real; 4],
    pub(super) f2: [Real; 4],
    pub(super) t2: [Real; 4],
}

// Constants of ODE's headers (common.h, contact.h, odeinit.h).
pub(super) const PARAM_LO_STOP: c_int = 0;
pub(super) const PARAM_HI_STOP: c_int = 1;
pub(super) const PARAM_VEL: c_int = 2;
pub(super) const PARAM_FMAX: c_int = 5;
pub(super) const PARAM_CFM: c_int = 8;
pub(super) const CONTACT_SOFT_ERP: c_int = 0x008;
pub(super) const CONTACT_SOFT_CFM: c_int = 0x010;
pub(super) const CONTACT_APPROX1: c_int = 0x7000;
pub(super) const JOINT_TYPE_CONTACT: c_int = 4;
pub(super) const AMOTOR_USER: c_int = 0;
pub(super) const ALLOCATE_MASK_ALL: c_uint = !0;

#[link(name = "ode")]
unsafe extern "C" {
    pub(super) fn dInitODE2(flags: c_uint) -> c_int;
    pub(super) fn dAllocateODEDataForThread(flags: c_uint) -> c_int;
    pub(super) fn dCheckConfiguration(token: *const c_char) -> c_int;

    pub(super) fn dWorldCreate() -> WorldId;
    pub(super) fn dWorldDestroy(w: WorldId);
    pub(super) fn dWorldSetGravity(w: WorldId, x: Real, y: Real, z: Real);
    pub(super) fn dWorldSetERP(w: WorldId, erp: Real);
    pub(super) fn dWorldSetCFM(w: WorldId, cfm: Real);
    pub(super) fn dWorldSetQuickStepNumIterations(w: WorldId, n: c_int);
    pub(super) fn dWorldQuickStep(w: WorldId, step: Real) -> c_int;
    pub(super) fn dRandGetSeed() -> c_ulong;
    pub(super) fn dRandSetSeed(seed: c_ulong);

    pub(super) fn dSimpleSpaceCreate(parent: SpaceId) -> SpaceId;
    pub(super) fn dSpaceDestroy(s: SpaceId);
    pub(super) fn dSpaceCollide(s: SpaceId, data: *mut c_void, callback: NearCallback);
    pub(super) fn dCollide(
        o1: GeomId,
        o2: GeomId,
        flags: c_int,
        contact: *mut ContactGeom,
        skip: c_int,
    ) -> c_int;

    pub(super) fn dBodyCreate(w: WorldId) -> BodyId;
    pub(super) fn dBodySetPosition(b: BodyId, x: Real, y: Real, z: Real);
    pub(super) fn dBodySetQuaternion(b: BodyId, q: *const Real);
    pub(super) fn dBodySetMass(b: BodyId, mass: *const Mass);
    pub(super) fn dBodySetKinematic(b: BodyId);
    pub(super) fn dBodyGetPosition(b: BodyId) -> *const Real;
    pub(super) fn dBodyGetQuaternion(b: BodyId) -> *const Real;
    pub(super) fn dAreConnectedExcluding(b1: BodyId, b2: BodyId, joint_type: c_int) -> c_int;

    pub(super) fn dMassSetZero(m: *mut Mass);
    pub(super) fn dMassSetBoxTotal(m: *mut Mass, total: Real, lx: Real, ly: Real, lz: Real);
    pub(super) fn dMassRotate(m: *mut Mass, r: *const Real);
    pub(super) fn dMassTranslate(m: *mut Mass, x: Real, y: Real, z: Real);
    pub(super) fn dMassAdd(a: *mut Mass, b: *const Mass);

    pub(super) fn dCreateBox(s: SpaceId, lx: Real, ly: Real, lz: Real) -> GeomId;
    pub(super) fn dCreatePlane(s: SpaceId, a: Real, b: Real, c: Real, d: Real) -> GeomId;
    pub(super) fn dGeomSetBody(g: GeomId, b: BodyId);
    pub(super) fn dGeomGetBody(g: GeomId) -> BodyId;
    pub(super) fn dGeomSetPosition(g: GeomId, x: Real, y: Real, z: Real);
    pub(super) fn dGeomSetQuaternion(g: GeomId, q: *const Real);
    pub(super) fn dGeomSetOffsetPosition(g: GeomId, x: Real, y: Real, z: Real);
    pub(super) fn dGeomSetOffsetQuaternion(g: GeomId, q: *const Real);
    pub(super) fn dGeomHeightfieldDataCreate() -> HeightfieldDataId;
    pub(super) fn dGeomHeightfieldDataDestroy(d: HeightfieldDataId);
    #[allow(clippy::too_many_arguments)]
    pub(super) fn dGeomHeightfieldDataBuildDouble(
        d: HeightfieldDataId,
        heights: *const f64,
        copy: c_int,
        width: Real,
        depth: Real,
        width_samples: c_int,
        depth_samples: c_int,
        scale: Real,
        offset: Real,
        thickness: Real,
        wrap: c_int,
    );
    pub(super) fn dCreateHeightfield(s: SpaceId, d: HeightfieldDataId, placeable: c_int) -> GeomId;

    pub(super) fn dJointGroupCreate(max_size: c_int) -> JointGroupId;
    pub(super) fn dJointGroupDestroy(g: JointGroupId);
    pub(super) fn dJointGroupEmpty(g: JointGroupId);
    pub(super) fn dJointCreateHinge(w: WorldId, g: JointGroupId) -> JointId;
    pub(super) fn dJointCreateAMotor(w: WorldId, g: JointGroupId) -> JointId;
    pub(super) fn dJointCreateContact(w: WorldId, g: JointGroupId, c: *const Contact) -> JointId;
    pub(super) fn dJointAttach(j: JointId, b1: BodyId, b2: BodyId);
    pub(super) fn dJointSetFeedback(j: JointId, f: *mut Feedback);
    pub(super) fn dJointSetHingeAnchor(j: JointId, x: Real, y: Real, z: Real);
    pub(super) fn dJointSetHingeAxis(j: JointId, x: Real, y: Real, z: Real);
    pub(super) fn dJointSetHingeParam(j: JointId, parameter: c_int, value: Real);
    pub(super) fn dJointGetHingeAngle(j: JointId) -> Real;
    pub(super) fn dJointGetHingeAngleRate(j: JointId) -> Real;
    pub(super) fn dJointSetAMotorMode(j: JointId, mode: c_int);
    pub(super) fn dJointSetAMotorNumAxes(j: JointId, num: c_int);
    pub(super) fn dJointSetAMotorAxis(
        j: JointId,
        anum: c_int,
        rel: c_int,
        x: Real,
        y: Real,
        z: Real,
    );
    pub(super) fn dJointSetAMotorParam(j: JointId, parameter: c_int, value: Real);
}
