//! Small value types mirroring MuJoCo enums and structs.

use mujoco_sys as sys;

/// The kinds of named model elements (a subset of `mjtObj`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ObjType {
    /// `mjOBJ_BODY`. In [`crate::Data::object_velocity`] this means the body's inertial
    /// (centre-of-mass) frame.
    Body,
    /// `mjOBJ_XBODY`: a body's own frame (same ids as [`ObjType::Body`]; no names of its own).
    XBody,
    /// `mjOBJ_JOINT`.
    Joint,
    /// `mjOBJ_GEOM`.
    Geom,
    /// `mjOBJ_SITE`.
    Site,
    /// `mjOBJ_ACTUATOR`.
    Actuator,
    /// `mjOBJ_SENSOR`.
    Sensor,
    /// `mjOBJ_KEY` (keyframes).
    Key,
}

impl ObjType {
    /// The `mjtObj` value passed to MuJoCo.
    pub fn to_raw(self) -> sys::mjtObj {
        match self {
            ObjType::Body => sys::mjOBJ_BODY,
            ObjType::XBody => sys::mjOBJ_XBODY,
            ObjType::Joint => sys::mjOBJ_JOINT,
            ObjType::Geom => sys::mjOBJ_GEOM,
            ObjType::Site => sys::mjOBJ_SITE,
            ObjType::Actuator => sys::mjOBJ_ACTUATOR,
            ObjType::Sensor => sys::mjOBJ_SENSOR,
            ObjType::Key => sys::mjOBJ_KEY,
        }
    }
}

/// Geometric primitive of a geom (`mjtGeom`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum GeomType {
    /// Infinite plane (`size[0..2]` are half-extents for rendering only).
    Plane,
    /// Height field.
    Hfield,
    /// Sphere, `size[0]` = radius in m.
    Sphere,
    /// Capsule, `size[0]` = radius, `size[1]` = half-length, in m.
    Capsule,
    /// Ellipsoid, `size` = semi-axes in m.
    Ellipsoid,
    /// Cylinder, `size[0]` = radius, `size[1]` = half-length, in m.
    Cylinder,
    /// Box, `size` = half-sizes in m.
    Box,
    /// Triangle mesh.
    Mesh,
    /// Any other raw `mjtGeom` value.
    Other(i32),
}

impl GeomType {
    /// Maps a raw `mjtGeom` value.
    pub fn from_raw(raw: i32) -> GeomType {
        match u32::try_from(raw) {
            Ok(sys::mjGEOM_PLANE) => GeomType::Plane,
            Ok(sys::mjGEOM_HFIELD) => GeomType::Hfield,
            Ok(sys::mjGEOM_SPHERE) => GeomType::Sphere,
            Ok(sys::mjGEOM_CAPSULE) => GeomType::Capsule,
            Ok(sys::mjGEOM_ELLIPSOID) => GeomType::Ellipsoid,
            Ok(sys::mjGEOM_CYLINDER) => GeomType::Cylinder,
            Ok(sys::mjGEOM_BOX) => GeomType::Box,
            Ok(sys::mjGEOM_MESH) => GeomType::Mesh,
            _ => GeomType::Other(raw),
        }
    }
}

/// MuJoCo's warning categories (`mjtWarning`), counted per [`crate::Data`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Warning {
    /// (Near) singular inertia matrix.
    Inertia,
    /// Too many contacts for `nconmax`.
    ContactFull,
    /// Too many constraints for `njmax`.
    CnstrFull,
    /// Too many visual geoms.
    VgeomFull,
    /// Bad number in `qpos`.
    BadQpos,
    /// Bad number in `qvel`.
    BadQvel,
    /// Bad number in `qacc`: MuJoCo reset the state (treat as divergence).
    BadQacc,
    /// Bad number in `ctrl`: all controls were zeroed.
    BadCtrl,
}

impl Warning {
    /// All warnings, in `mjtWarning` order.
    pub const ALL: [Warning; 8] = [
        Warning::Inertia,
        Warning::ContactFull,
        Warning::CnstrFull,
        Warning::VgeomFull,
        Warning::BadQpos,
        Warning::BadQvel,
        Warning::BadQacc,
        Warning::BadCtrl,
    ];

    /// The `mjtWarning` index.
    pub fn to_raw(self) -> sys::mjtWarning {
        match self {
            Warning::Inertia => sys::mjWARN_INERTIA,
            Warning::ContactFull => sys::mjWARN_CONTACTFULL,
            Warning::CnstrFull => sys::mjWARN_CNSTRFULL,
            Warning::VgeomFull => sys::mjWARN_VGEOMFULL,
            Warning::BadQpos => sys::mjWARN_BADQPOS,
            Warning::BadQvel => sys::mjWARN_BADQVEL,
            Warning::BadQacc => sys::mjWARN_BADQACC,
            Warning::BadCtrl => sys::mjWARN_BADCTRL,
        }
    }
}

/// One detected contact (a copy of the geometric part of `mjContact`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Signed distance between the geoms in m; negative = penetration.
    pub dist: f64,
    /// Contact point in world coordinates (m), midway between the surfaces.
    pub pos: [f64; 3],
    /// Contact frame, row-major 3×3: row 0 (`[0..3]`) is the unit normal pointing from
    /// geom1 to geom2, rows 1–2 the tangents. Rows are world-frame unit vectors.
    pub frame: [f64; 9],
    /// First geom id.
    pub geom1: usize,
    /// Second geom id.
    pub geom2: usize,
    /// Body of `geom1`.
    pub body1: usize,
    /// Body of `geom2`.
    pub body2: usize,
    /// Index of this contact's first row in the constraint arrays (`efc_*`); `None` if it is
    /// not in the constraint set (excluded or beyond `njmax`; then its force is zero).
    pub efc_address: Option<usize>,
}

impl Contact {
    /// Penetration depth in m: `max(0, -dist)`.
    pub fn depth_m(&self) -> f64 {
        (-self.dist).max(0.0)
    }

    /// Unit contact normal in world coordinates, pointing from geom1 to geom2.
    pub fn normal(&self) -> [f64; 3] {
        [self.frame[0], self.frame[1], self.frame[2]]
    }
}
