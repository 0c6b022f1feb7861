//! The whole-body model `body44` and the marker → torques pipeline.
//!
//! ## `body44` ([`body44_model`])
//! 16 anatomical segments as in seed 002 Fig. 1a (lower torso = base, upper torso, neck, head,
//! upper arms, forearms, hands, thighs, shanks, feet), 15 joints, **44 degrees of freedom**: 6 of
//! the lower torso plus 38 rotations. Seed 002 does not list its 38 rotations joint by joint (its
//! extra "mathematically distinguishable" bodies carry some of them), so the distribution here is
//! this crate's choice: revolute knees (1 each), universal ankles and T12–L1 joint (2 each, as in
//! the seed), spherical hips, C7–T1, neck–head, shoulders, elbows (flexion, carrying angle,
//! pronation) and wrists (3 each): 2 + 4 + 2 + 3·(2 + 1 + 1 + 2 + 2 + 2) = 38. Bodies of two
//! points and a vector for neck, arms, forearms, thighs, shanks and the torso parts, of three
//! points and a vector for hands, feet and head (seed 002 §2). Segment parameters from de Leva
//! (1996) scaled by height and mass ([`crate::anthropometry`]); de Leva's head segment includes
//! the neck: the neck is given one quarter of its mass and the lower third of its length (an
//! assumption of this crate, not de Leva's); the lower torso is de Leva's lower + middle trunk.
//! Body frames in the neutral standing posture: x anterior, y up, z to the right (ISB, ground
//! Y-up like OpenSim); every joint sequence is z–x–y (flexion, ab/adduction, axial rotation;
//! Wu et al. 2002).
//!
//! **Checked against a joint-coordinate tree, whole body** (`tests/pinocchio_body44.rs`):
//! for the same motion and inertial parameters, every net torque (all 3 angles of all 16
//! joints, root included, locked angles' constraint moments included), reaction force and
//! reaction moment equals Pinocchio 4.1.0's RNEA on the equivalent tree of revolutes to 1e-8 of
//! each series' largest magnitude (measured ≤ 3e-14) over 41 frames of a 44-DOF motion with
//! loads on both feet and two straight-knee frames per knee. The tree is exported exactly from
//! Rust ([`crate::samples::tree_parameters_json`] of [`crate::samples::body44_golden`], 75 kg,
//! 1.78 m, non-zero locked angles; `examples/body44_tree.rs`) and built in Pinocchio by
//! `tools/golden/natural3d_body44.py`.
//!
//! ## Relation to seed 002's 33 bodies and 141 coordinates
//! Seed 002 §2 represents the 16 segments by 33 rigid bodies described by 25 points and 22 unit
//! vectors (141 natural coordinates), with 97 non-redundant kinematic constraints, so
//! 141 − 97 = 44 DOF, each then driven (44 drivers, 141 equations). Contiguous segments *share*
//! points and vectors, and to obtain every reaction component as a multiplier the seed adds
//! bodies "physically the same but mathematically distinguishable" at the joints, so that only
//! revolute and universal joints remain (a spherical hip or shoulder becomes a chain of them).
//! The text does not list which of the 17 extra bodies sits at which joint (that is its
//! Fig. 1b, not reproduced in the text), so the correspondence here is by role, not body by
//! body. This model has **no extra bodies**: (i) nothing is shared — each of the 16 bodies owns
//! its points and vector, and the distal body's origin `r_i` is a separate coordinate tied to
//! the parent's joint point by 3 coincidence equations, whose multipliers are the three
//! reaction-force components (the role of the seed's duplicated joint points); (ii) the
//! intermediate links of a revolute/universal chain are replaced by three scalar-product
//! equations on the relative orientation of parent and child joint frames, one per Cardan
//! angle ([`crate::rot`]): a driver for each of the 38 driven rotations, a constant-angle
//! constraint for each of the 7 locked ones (T12–L1 axial rotation, 2 per knee, ankle
//! rotation), whose multipliers are the torques and constraint moments (the role of the seed's
//! duplicated joint axes and revolute/universal bodies). Counts of `body44` (checked by
//! `tests/body44.rs`, `coordinate_and_constraint_counts`): 11 bodies of two points + vector (9
//! coordinates, 3 rigid constraints) and 5 of three points + vector (12, 6): `n_q` = 99 + 60 =
//! **159** coordinates (37 points, 16 vectors); kinematic constraints 63 rigid + 45 joint-point +
//! 7 locked rotations = **115**; 159 − 115 = **44 DOF**, driven by 6 root + 38 joint drivers;
//! `n_constraints()` = 115 + 44 = 159 = `n_q`, so the multipliers are unique (seed: 141 = 97 +
//! 44). The 18 extra coordinates are the price of not sharing points; they buy a leaves-to-root
//! block solve ([`crate::inverse`]) and the reactions as plain multipliers.
//!
//! ## Real-data pipeline: lower limbs ([`run_legs`])
//! The marker → torques pipeline that is implemented and tested on real data
//! (`subject01_walk.trc` of OpenSim's gait10dof18musc example, with its static trial and ground
//! reactions) uses the *lower-body part of body44*: lower torso (pelvis), thighs, shanks and feet
//! (7 bodies, 6 + 2·(3 + 1 + 2) = 18 DOF). Hip, knee and ankle torques and reactions are computed
//! from the feet upwards, so they are exactly those the full model would give for the same leg
//! kinematics; what the upper body changes is only the pelvis residual. The whole-body pipeline with a
//! landmark mapping for the trunk, arms and head (Helen Hayes full-body set) is
//! [`crate::jump::run_jump`].
//!
//! Steps (seed 002 §4): markers low-pass filtered (zero-lag Butterworth); joint centres from
//! the static trial (knee and ankle: midpoints of the epicondyle / malleolus markers expressed in
//! the thigh and shank marker clusters; hip: Bell, Pedersen & Brand 1990 from the ASIS and sacral
//! markers); landmarks made consistent (constant thigh and shank lengths, rigid pelvis and foot:
//! `myodyn_kinematics::make_consistent`); segment frames and joint angles; the locked angles of
//! the revolute knee and universal ankle set to their trial means; angles differentiated (5-point
//! central differences); natural coordinates rebuilt from the angles (so every constraint holds
//! exactly); inverse dynamics per frame with the measured ground reactions on the feet.
//!
//! ## Output signs
//! `<joint>_<side>_<axis>` columns: the net moment (N·m) the proximal segment exerts on the distal
//! one, as the generalised force of the joint angle, positive for hip/knee flexion, ankle
//! dorsiflexion, adduction and internal rotation, ankle inversion, on either side (the left side's
//! ab/adduction and rotation angles are sign-flipped to make this so). Knee adduction/rotation and
//! ankle rotation are locked: their columns are constraint (reaction) moments. Reactions
//! `<joint>_<side>_fx/_fy/_fz`: force on the distal segment, ground axes (N).

use crate::anthropometry::{self as al, SegmentParameters};
use crate::error::{Natural3dError, Result};
use crate::inverse::{inverse_dynamics, Data, ExternalLoad};
use crate::model::{BodyKind, BodySpec, Inertia, JointSpec, Model};
use crate::pipeline::{
    clean_marker_column, frame_xz, frame_yz, lowpass_xyz, peak_moments_per_kg,
    push_residual_columns, record_joint, record_residual, spread, unwrap_and_differentiate,
    write_summary, write_tables, FrameKinematics, Tables,
};
use crate::rot::Sequence;
use myodyn_mocap::MarkerSet;
use nalgebra::{Matrix3, Vector3};
use std::path::{Path, PathBuf};

/// Subject anthropometry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Subject {
    /// Body mass (kg).
    pub mass_kg: f64,
    /// Standing height (m).
    pub height_m: f64,
}

fn names(a: &str, b: &str, c: &str) -> [String; 3] {
    [a.into(), b.into(), c.into()]
}

fn joint(
    name: &str,
    parent: usize,
    loc: Vector3<f64>,
    driven: [bool; 3],
    axes: [&str; 3],
) -> JointSpec {
    JointSpec {
        name: name.into(),
        parent: Some(parent),
        location_in_parent: loc,
        frame_in_parent: Matrix3::identity(),
        frame_in_child: Matrix3::identity(),
        sequence: Sequence::ZXY,
        driven,
        locked: [0.0; 3],
        axis_names: names(axes[0], axes[1], axes[2]),
    }
}

/// A segment hanging down (`down = true`, limbs: COM below the proximal joint) or standing up
/// from its proximal joint (trunk parts), two points + vector, de Leva parameters.
fn long_segment(
    name: &str,
    p: &SegmentParameters,
    mass: f64,
    len: f64,
    down: bool,
    j: JointSpec,
) -> BodySpec {
    let s = if down { -1.0 } else { 1.0 };
    // for trunk parts (proximal = superior in de Leva) the COM measured from our proximal (lower) end is 1 − c
    let c = if down {
        p.com_fraction
    } else {
        1.0 - p.com_fraction
    };
    BodySpec {
        name: name.into(),
        kind: BodyKind::TwoPointsOneVector,
        point_j: Vector3::new(0.0, s * len, 0.0),
        point_k: Vector3::zeros(),
        vector_u: Vector3::new(0.0, 0.0, 1.0),
        inertia: Inertia {
            mass: p.mass(mass),
            com: Vector3::new(0.0, s * c * len, 0.0),
            inertia: al::inertia_tensor(p, mass, len),
        },
        joint: j,
    }
}

/// Subject-specific geometry of body44 (m, body frames of the module docs: x anterior, y along
/// the segment, z to the right). [`Body44Geometry::scaled`] gives de Leva's lengths scaled by
/// height; the jump pipeline ([`crate::jump`]) measures them from markers.
#[derive(Clone, Debug, PartialEq)]
pub struct Body44Geometry {
    /// Lower torso: root origin (mid-hip level) to the T12–L1 joint, along y.
    pub lower_torso: f64,
    /// Hip centres (right, left) in the lower-torso frame.
    pub hips: [Vector3<f64>; 2],
    /// Upper torso: T12–L1 to C7–T1, along y.
    pub upper_torso: f64,
    /// Shoulder centres (right, left) in the upper-torso frame.
    pub shoulders: [Vector3<f64>; 2],
    /// Neck: C7–T1 to the neck–head joint.
    pub neck: f64,
    /// Head: neck–head joint to the vertex.
    pub head: f64,
    /// Upper arm, forearm, hand lengths (right, left): shoulder–elbow, elbow–wrist,
    /// wrist–3rd metacarpale.
    pub arms: [[f64; 3]; 2],
    /// Legs (right, left).
    pub legs: [LegGeometry; 2],
    /// Locked angles (rad) of the T12–L1 joint (θ3), knees (θ2, θ3), ankles (θ3), right/left;
    /// the other entries are ignored.
    pub t12l1_locked: [f64; 3],
    /// Knee locked angles per side.
    pub knee_locked: [[f64; 3]; 2],
    /// Ankle locked angles per side.
    pub ankle_locked: [[f64; 3]; 2],
    /// Stature scale `height / 1.741 m` used for the head's and hands' third points.
    pub scale: f64,
}

impl Body44Geometry {
    /// de Leva (1996) lengths scaled by `height_m`; hips ±0.1 m, shoulders ±0.18 m (for 1.741 m)
    /// and 3 cm below C7–T1; the neck is the lower third of de Leva's head + neck length.
    pub fn scaled(height_m: f64) -> Body44Geometry {
        let h = height_m;
        let l = |p: &SegmentParameters| p.scaled_length(h);
        let k = h / al::DE_LEVA_STATURE_M;
        let pelvis_half = 0.5 * 0.2 * k;
        let lut = l(&al::UPPER_TRUNK);
        let shoulder_half = 0.5 * 0.36 * k;
        let lh = l(&al::HEAD);
        let arm = [l(&al::UPPER_ARM), l(&al::FOREARM), l(&al::HAND)];
        Body44Geometry {
            lower_torso: l(&al::LOWER_TRUNK) + l(&al::MIDDLE_TRUNK),
            hips: [1.0, -1.0].map(|s| Vector3::new(0.0, 0.0, s * pelvis_half)),
            upper_torso: lut,
            shoulders: [1.0, -1.0].map(|s| Vector3::new(0.0, lut - 0.03, s * shoulder_half)),
            neck: lh / 3.0,
            head: 2.0 * lh / 3.0,
            arms: [arm, arm],
            legs: [LegGeometry::scaled(h), LegGeometry::scaled(h)],
            t12l1_locked: [0.0; 3],
            knee_locked: [[0.0; 3]; 2],
            ankle_locked: [[0.0; 3]; 2],
            scale: k,
        }
    }
}

/// The 44-DOF whole-body model for a subject, segment lengths from de Leva scaled by height
/// (see the module docs for the structure). Gravity −9.81 m/s² along ground y.
///
/// # Errors
/// Non-positive mass or height.
pub fn body44_model(subject: Subject) -> Result<Model> {
    if !(subject.height_m > 0.0 && subject.height_m.is_finite()) {
        return Err(Natural3dError::Model {
            body: "body44".into(),
            reason: format!(
                "mass {} kg and height {} m must be positive",
                subject.mass_kg, subject.height_m
            ),
        });
    }
    body44_with_geometry(subject.mass_kg, &Body44Geometry::scaled(subject.height_m))
}

/// body44 with a given geometry and de Leva (1996) mass fractions and radii of gyration applied
/// to the given lengths, for a body mass of `mass_kg`. Gravity −9.81 m/s² along ground y.
///
/// # Errors
/// Non-positive mass or lengths, or a geometry the model builder rejects (named body).
pub fn body44_with_geometry(mass_kg: f64, g: &Body44Geometry) -> Result<Model> {
    let m = mass_kg;
    let lens_ok = [g.lower_torso, g.upper_torso, g.neck, g.head]
        .iter()
        .chain(g.arms.iter().flatten())
        .chain(
            g.legs
                .iter()
                .flat_map(|l| [l.thigh, l.shank])
                .collect::<Vec<_>>()
                .iter(),
        )
        .all(|v| v.is_finite() && *v > 0.0);
    if !(m > 0.0 && m.is_finite() && lens_ok) {
        return Err(Natural3dError::Model {
            body: "body44".into(),
            reason: format!("mass {m} kg and every segment length must be positive and finite"),
        });
    }
    // lower torso: de Leva lower + middle trunk, combined (parallel axes along y), their lengths
    // in de Leva's proportion
    let (lt, mt) = (al::LOWER_TRUNK, al::MIDDLE_TRUNK);
    let split = lt.length_m / (lt.length_m + mt.length_m);
    let (llt, lmt) = (g.lower_torso * split, g.lower_torso * (1.0 - split));
    let (m1, m2) = (lt.mass(m), mt.mass(m));
    let c1 = llt * (1.0 - lt.com_fraction);
    let c2 = llt + lmt * (1.0 - mt.com_fraction);
    let cm = (m1 * c1 + m2 * c2) / (m1 + m2);
    let i1 = al::inertia_tensor(&lt, m, llt);
    let i2 = al::inertia_tensor(&mt, m, lmt);
    let shift =
        |mm: f64, d: f64| Matrix3::from_diagonal(&Vector3::new(mm * d * d, 0.0, mm * d * d));
    let ilt = i1 + i2 + shift(m1, c1 - cm) + shift(m2, c2 - cm);
    let mut specs = vec![BodySpec {
        name: "lower_torso".into(),
        kind: BodyKind::TwoPointsOneVector,
        point_j: Vector3::new(0.0, g.lower_torso, 0.0),
        point_k: Vector3::zeros(),
        vector_u: Vector3::new(0.0, 0.0, 1.0),
        inertia: Inertia {
            mass: m1 + m2,
            com: Vector3::new(0.0, cm, 0.0),
            inertia: ilt,
        },
        joint: JointSpec {
            name: "lower_torso".into(),
            parent: None,
            location_in_parent: Vector3::zeros(),
            frame_in_parent: Matrix3::identity(),
            frame_in_child: Matrix3::identity(),
            sequence: Sequence::ZXY,
            driven: [true; 3],
            locked: [0.0; 3],
            axis_names: names("tilt", "obliquity", "rotation"),
        },
    }];
    let ut = al::UPPER_TRUNK;
    let lut = g.upper_torso;
    let mut tj = joint(
        "t12l1",
        0,
        Vector3::new(0.0, g.lower_torso, 0.0),
        [true, true, false],
        ["flexion", "lateral_bending", "rotation"],
    );
    tj.locked = g.t12l1_locked;
    specs.push(long_segment("upper_torso", &ut, m, lut, false, tj));
    let hd = al::HEAD;
    let (lneck, lhead) = (g.neck, g.head);
    let lh = lneck + lhead;
    let neck_p = SegmentParameters {
        mass_fraction: hd.mass_fraction * 0.25,
        com_fraction: 0.5,
        ..hd
    };
    specs.push(long_segment(
        "neck",
        &neck_p,
        m,
        lneck,
        false,
        joint(
            "c7t1",
            1,
            Vector3::new(0.0, lut, 0.0),
            [true; 3],
            ["flexion", "lateral_bending", "rotation"],
        ),
    ));
    let head_m = hd.mass(m) * 0.75;
    specs.push(BodySpec {
        name: "head".into(),
        kind: BodyKind::ThreePointsOneVector,
        point_j: Vector3::new(0.0, lhead, 0.0),
        point_k: Vector3::new(0.1 * g.scale, 0.5 * lhead, 0.0),
        vector_u: Vector3::new(0.0, 0.0, 1.0),
        inertia: Inertia {
            mass: head_m,
            com: Vector3::new(0.0, 0.55 * lhead, 0.0),
            inertia: al::inertia_tensor(&hd, m * 0.75, lh),
        },
        joint: joint(
            "neck_head",
            2,
            Vector3::new(0.0, lneck, 0.0),
            [true; 3],
            ["flexion", "lateral_bending", "rotation"],
        ),
    });
    for (si, side) in ["r", "l"].iter().enumerate() {
        let (ua, fa, ha) = (al::UPPER_ARM, al::FOREARM, al::HAND);
        let [lua, lfa, lha] = g.arms[si];
        let ia = specs.len();
        specs.push(long_segment(
            &format!("upper_arm_{side}"),
            &ua,
            m,
            lua,
            true,
            joint(
                &format!("shoulder_{side}"),
                1,
                g.shoulders[si],
                [true; 3],
                ["flexion", "adduction", "rotation"],
            ),
        ));
        specs.push(long_segment(
            &format!("forearm_{side}"),
            &fa,
            m,
            lfa,
            true,
            joint(
                &format!("elbow_{side}"),
                ia,
                Vector3::new(0.0, -lua, 0.0),
                [true; 3],
                ["flexion", "carrying", "pronation"],
            ),
        ));
        specs.push(BodySpec {
            name: format!("hand_{side}"),
            kind: BodyKind::ThreePointsOneVector,
            point_j: Vector3::new(0.0, -lha, 0.0),
            point_k: Vector3::new(0.03, -0.5 * lha, 0.0),
            vector_u: Vector3::new(0.0, 0.0, 1.0),
            inertia: Inertia {
                mass: ha.mass(m),
                com: Vector3::new(0.0, -ha.com_fraction * lha, 0.0),
                inertia: al::inertia_tensor(&ha, m, lha),
            },
            joint: joint(
                &format!("wrist_{side}"),
                ia + 1,
                Vector3::new(0.0, -lfa, 0.0),
                [true; 3],
                ["flexion", "deviation", "rotation"],
            ),
        });
    }
    for (si, (side, s)) in [("r", 1.0), ("l", -1.0)].into_iter().enumerate() {
        legs_into(
            &mut specs,
            side,
            s,
            m,
            &g.legs[si],
            g.hips[si],
            g.knee_locked[si],
            g.ankle_locked[si],
        );
    }
    Model::new(specs, Vector3::new(0.0, -9.81, 0.0))
}

/// Lengths of one leg (m) and foot points in the foot frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegGeometry {
    /// Hip to knee centre.
    pub thigh: f64,
    /// Knee to ankle centre.
    pub shank: f64,
    /// Heel in the foot frame (origin at the ankle centre).
    pub heel: Vector3<f64>,
    /// Toe tip in the foot frame.
    pub toe: Vector3<f64>,
}

impl LegGeometry {
    /// de Leva lengths scaled by height; heel 5 cm behind / 6 cm below the ankle, toe along the
    /// foot length.
    pub fn scaled(h: f64) -> LegGeometry {
        let k = h / al::DE_LEVA_STATURE_M;
        let lf = al::FOOT.scaled_length(h);
        LegGeometry {
            thigh: al::THIGH.scaled_length(h),
            shank: al::SHANK.scaled_length(h),
            heel: Vector3::new(-0.05 * k, -0.06 * k, 0.0),
            toe: Vector3::new(lf - 0.05 * k, -0.07 * k, 0.0),
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn legs_into(
    specs: &mut Vec<BodySpec>,
    side: &str,
    _s: f64,
    m: f64,
    g: &LegGeometry,
    hip: Vector3<f64>,
    knee_locked: [f64; 3],
    ankle_locked: [f64; 3],
) {
    let (th, sh, ft) = (al::THIGH, al::SHANK, al::FOOT);
    let it = specs.len();
    specs.push(long_segment(
        &format!("thigh_{side}"),
        &th,
        m,
        g.thigh,
        true,
        joint(
            &format!("hip_{side}"),
            0,
            hip,
            [true; 3],
            ["flexion", "adduction", "rotation"],
        ),
    ));
    let mut kj = joint(
        &format!("knee_{side}"),
        it,
        Vector3::new(0.0, -g.thigh, 0.0),
        [true, false, false],
        ["flexion", "adduction", "rotation"],
    );
    kj.locked = knee_locked;
    specs.push(long_segment(
        &format!("shank_{side}"),
        &sh,
        m,
        g.shank,
        true,
        kj,
    ));
    let mut aj = joint(
        &format!("ankle_{side}"),
        it + 1,
        Vector3::new(0.0, -g.shank, 0.0),
        [true, true, false],
        ["dorsiflexion", "inversion", "rotation"],
    );
    aj.locked = ankle_locked;
    let lf = (g.toe - g.heel).norm();
    let com = g.heel + (g.toe - g.heel) * ft.com_fraction;
    // foot inertia: long axis along heel→toe (x in the foot frame), de Leva radii
    let [ix, iy, iz] = ft.principal_moments(m, lf);
    specs.push(BodySpec {
        name: format!("foot_{side}"),
        kind: BodyKind::ThreePointsOneVector,
        point_j: g.heel,
        point_k: g.toe,
        vector_u: Vector3::new(0.0, 0.0, 1.0),
        inertia: Inertia {
            mass: ft.mass(m),
            com,
            inertia: Matrix3::from_diagonal(&Vector3::new(iy, ix, iz)),
        },
        joint: aj,
    });
}

// ------------------------------------------------------------------------------------------
// Real-data pipeline (lower limbs)
// ------------------------------------------------------------------------------------------

/// Marker labels used by [`run_legs`] (defaults: OpenSim's gait10dof18musc / subject01 set).
#[derive(Clone, Debug, PartialEq)]
pub struct LegMarkers {
    /// Right and left ASIS.
    pub asis: [String; 2],
    /// Sacral marker.
    pub sacrum: String,
    /// Thigh cluster (3 markers) right, left.
    pub thigh_cluster: [[String; 3]; 2],
    /// Shank cluster right, left.
    pub shank_cluster: [[String; 3]; 2],
    /// Knee lateral/medial epicondyle (static trial) right, left.
    pub knee: [[String; 2]; 2],
    /// Ankle lateral/medial malleolus (static trial) right, left.
    pub ankle: [[String; 2]; 2],
    /// Foot markers: heel, toe tip, midfoot superior, right and left.
    pub foot: [[String; 3]; 2],
}

impl Default for LegMarkers {
    fn default() -> Self {
        let s = |a: &str| a.to_string();
        LegMarkers {
            asis: [s("R.ASIS"), s("L.ASIS")],
            sacrum: s("V.Sacral"),
            thigh_cluster: ["R", "L"].map(|p| {
                [
                    format!("{p}.Thigh.Upper"),
                    format!("{p}.Thigh.Front"),
                    format!("{p}.Thigh.Rear"),
                ]
            }),
            shank_cluster: ["R", "L"].map(|p| {
                [
                    format!("{p}.Shank.Upper"),
                    format!("{p}.Shank.Front"),
                    format!("{p}.Shank.Rear"),
                ]
            }),
            knee: ["R", "L"].map(|p| [format!("{p}.Knee.Lat"), format!("{p}.Knee.Med")]),
            ankle: ["R", "L"].map(|p| [format!("{p}.Ankle.Lat"), format!("{p}.Ankle.Med")]),
            foot: ["R", "L"].map(|p| {
                [
                    format!("{p}.Heel"),
                    format!("{p}.Toe.Tip"),
                    format!("{p}.Midfoot.Sup"),
                ]
            }),
        }
    }
}

/// A measured ground reaction on one foot, sampled at `time` (ground axes of the marker data).
#[derive(Clone, Debug, PartialEq)]
pub struct FootForce {
    /// 0 = right foot, 1 = left foot.
    pub side: usize,
    /// Sample times (s), strictly increasing.
    pub time: Vec<f64>,
    /// Force on the foot (N).
    pub force: Vec<[f64; 3]>,
    /// Centre of pressure (m).
    pub point: Vec<[f64; 3]>,
    /// Free moment about the centre of pressure (N·m).
    pub torque: Vec<[f64; 3]>,
    /// Source file (for messages).
    pub source: PathBuf,
}

/// Options of [`run_legs`].
#[derive(Clone, Debug, PartialEq)]
pub struct LegsOptions {
    /// Marker labels.
    pub markers: LegMarkers,
    /// Marker low-pass cut-off (Hz; seed 002 used 4–6 Hz).
    pub marker_cutoff_hz: f64,
    /// Ground-reaction low-pass cut-off (Hz), applied before resampling to the marker times.
    pub grf_cutoff_hz: f64,
    /// Butterworth order of each pass.
    pub order: usize,
    /// A foot is loaded when the vertical force exceeds this (N).
    pub contact_threshold_n: f64,
    /// Ground vertical axis index of the data (1 = y for OpenSim files, 2 = z for C3D).
    pub vertical_axis: usize,
    /// Linear solver of the kinematic-consistency step (default: the fast Schur route; the
    /// dense pseudo-inverse reference is kept for comparisons).
    pub consistency_solver: myodyn_kinematics::ConsistencySolver,
}

impl Default for LegsOptions {
    fn default() -> Self {
        LegsOptions {
            markers: LegMarkers::default(),
            marker_cutoff_hz: 6.0,
            grf_cutoff_hz: 6.0,
            order: 2,
            contact_threshold_n: 20.0,
            vertical_axis: 1,
            consistency_solver: myodyn_kinematics::ConsistencySolver::default(),
        }
    }
}

/// Results of [`run_legs`].
#[derive(Clone, Debug)]
pub struct LegsResult {
    /// The model used (7 bodies, subject-specific lengths).
    pub model: Model,
    /// Frame times (s).
    pub time: Vec<f64>,
    /// Moment column names (`hip_r_flexion`, …).
    pub moment_columns: Vec<String>,
    /// `moments[column][frame]` (N·m).
    pub moments: Vec<Vec<f64>>,
    /// Reaction column names (`hip_r_fx`, …, `pelvis_residual_fx`, …).
    pub reaction_columns: Vec<String>,
    /// `reactions[column][frame]` (N).
    pub reactions: Vec<Vec<f64>>,
    /// Joint angle column names (`hip_r_flexion_deg`, …).
    pub angle_columns: Vec<String>,
    /// `angles[column][frame]` (degrees, same signs as the moments).
    pub angles: Vec<Vec<f64>>,
    /// Largest range over the trial of a segment length (thigh, shank, foot and pelvis
    /// distances) of the measured landmarks (m).
    pub length_variation_before: f64,
    /// The same for the model's points (m): constant by construction, up to rounding.
    pub length_variation_after: f64,
    /// RMS distance between the consistent landmarks and the model's points (m).
    pub landmark_rms_m: f64,
    /// Body mass used (kg).
    pub mass_kg: f64,
    /// The kinematically consistent landmarks, `[landmark][frame]` (m, data axes): 0 RASIS,
    /// 1 LASIS, 2 SACR, then per side (right, left; base 3 + 7 s) HJC, KJC, AJC, heel, toe, knee
    /// axis point, ankle axis point.
    pub consistent_landmarks: Vec<Vec<[f64; 3]>>,
    /// Frames where the consistency step fell back to the dense reference solver.
    pub consistency_fallback_frames: usize,
    /// The consistency step's inputs (all landmarks, one problem), as solved: re-run with
    /// [`myodyn_kinematics::ConsistencyProblem::solve`].
    pub consistency_problem: myodyn_kinematics::ConsistencyProblem<3>,
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

struct Traj<'a> {
    ms: &'a MarkerSet,
    data: Vec<Vec<[f64; 3]>>,
}

impl<'a> Traj<'a> {
    fn get(&self, label: &str) -> Result<&Vec<[f64; 3]>> {
        let i = self
            .ms
            .index_of(label)
            .ok_or_else(|| Natural3dError::Marker {
                file: self.ms.source.clone(),
                marker: label.into(),
                frame: usize::MAX,
                reason: format!(
                    "marker not in the file; it has: {}",
                    self.ms.labels.join(", ")
                ),
            })?;
        Ok(&self.data[i])
    }
}

fn prepared<'a>(
    ms: &'a MarkerSet,
    labels: &[&str],
    cutoff: Option<(f64, usize)>,
) -> Result<Traj<'a>> {
    let mut data = vec![Vec::new(); ms.n_markers()];
    for &l in labels {
        let i = ms.index_of(l).ok_or_else(|| Natural3dError::Marker {
            file: ms.source.clone(),
            marker: l.into(),
            frame: usize::MAX,
            reason: format!("marker not in the file; it has: {}", ms.labels.join(", ")),
        })?;
        let mut cols = [
            vec![0.0; ms.n_frames()],
            vec![0.0; ms.n_frames()],
            vec![0.0; ms.n_frames()],
        ];
        for (f, p) in ms.positions[i].iter().enumerate() {
            for a in 0..3 {
                cols[a][f] = p[a];
            }
        }
        for col in cols.iter_mut() {
            // interior gaps of up to 0.25 s filled by cubic splines; a gap at an end is an error
            clean_marker_column(
                col,
                ms.rate_hz,
                cutoff,
                &ms.source,
                l,
                "missing sample that cannot be interpolated",
            )?;
        }
        data[i] = (0..ms.n_frames())
            .map(|f| [cols[0][f], cols[1][f], cols[2][f]])
            .collect();
    }
    Ok(Traj { ms, data })
}

/// Pelvis anatomical frame (x anterior, y up, z right) and origin (mid-ASIS) from ASIS and sacrum.
pub(crate) fn pelvis_frame(
    rasis: Vector3<f64>,
    lasis: Vector3<f64>,
    sacr: Vector3<f64>,
) -> (Matrix3<f64>, Vector3<f64>, f64) {
    let o = 0.5 * (rasis + lasis);
    let z = (rasis - lasis).normalize();
    let xt = o - sacr;
    let y = z.cross(&xt).normalize();
    let x = y.cross(&z);
    (Matrix3::from_columns(&[x, y, z]), o, (rasis - lasis).norm())
}

/// Hip joint centres (right, left) in the pelvis frame (Bell, Pedersen & Brand 1990: 19 % of the
/// inter-ASIS width posterior, 30 % inferior, 36 % lateral of the ASIS midpoint).
pub(crate) fn hjc_local(w: f64) -> [Vector3<f64>; 2] {
    [
        Vector3::new(-0.19 * w, -0.30 * w, 0.36 * w),
        Vector3::new(-0.19 * w, -0.30 * w, -0.36 * w),
    ]
}

/// The names of [`LegsResult::consistent_landmarks`], in their order (`R`/`L` prefix per
/// side), and the lines of a stick figure between them (index pairs): the pelvis triangle, the
/// hip centres, per leg hip → knee → ankle → heel → toe → ankle.
pub fn legs_stick_figure_lines() -> (Vec<String>, Vec<(usize, usize)>) {
    let mut names: Vec<String> = ["RASIS", "LASIS", "SACR"].iter().map(|s| s.to_string()).collect();
    for side in ["R", "L"] {
        for k in ["HJC", "KJC", "AJC", "HEEL", "TOE", "KAX", "AAX"] {
            names.push(format!("{side}{k}"));
        }
    }
    let leg = |s: usize, k: usize| 3 + 7 * s + k;
    let mut lines = vec![(0, 1), (1, 2), (2, 0), (leg(0, 0), leg(1, 0))];
    for s in 0..2 {
        lines.extend([(leg(s, 0), leg(s, 1)), (leg(s, 1), leg(s, 2)), (leg(s, 2), leg(s, 3)), (leg(s, 3), leg(s, 4)), (leg(s, 4), leg(s, 2))]);
    }
    (names, lines)
}

/// Runs the lower-limb part of body44 on a walking (or jumping) trial.
///
/// `walk`: the trial's markers; `static_trial`: a standing trial with the knee and ankle
/// epicondyle/malleolus markers; `forces`: measured ground reactions (any rate; they are
/// low-pass filtered and interpolated at the marker times); `subject`: mass and height (the height
/// is used only where no marker gives a length). Ground axes are those of the marker files.
///
/// # Errors
/// Missing markers (file, label), unfillable gaps (frame), filter failures, a singular frame.
pub fn run_legs(
    walk: &MarkerSet,
    static_trial: &MarkerSet,
    forces: &[FootForce],
    subject: Subject,
    opts: &LegsOptions,
) -> Result<LegsResult> {
    let mk = &opts.markers;
    let vert = opts.vertical_axis.min(2);
    let mut gravity = Vector3::zeros();
    gravity[vert] = -9.81;
    // ---- static calibration (unfiltered mean over frames) ----
    let mut slabels: Vec<&str> = vec![&mk.asis[0], &mk.asis[1], &mk.sacrum];
    for s in 0..2 {
        slabels.extend(mk.thigh_cluster[s].iter().map(|x| x.as_str()));
        slabels.extend(mk.shank_cluster[s].iter().map(|x| x.as_str()));
        slabels.extend(mk.knee[s].iter().map(|x| x.as_str()));
        slabels.extend(mk.ankle[s].iter().map(|x| x.as_str()));
        slabels.extend(mk.foot[s].iter().map(|x| x.as_str()));
    }
    let st = prepared(static_trial, &slabels, None)?;
    let nfs = static_trial.n_frames();
    let mean_local = |cluster: &[String; 3],
                      pt: &dyn Fn(usize) -> Result<Vector3<f64>>|
     -> Result<Vector3<f64>> {
        let (a, b, c) = (
            st.get(&cluster[0])?,
            st.get(&cluster[1])?,
            st.get(&cluster[2])?,
        );
        let mut acc = Vector3::zeros();
        for f in 0..nfs {
            let r = frame_xz(v3(a[f]), v3(b[f]), v3(c[f]));
            acc += r.transpose() * (pt(f)? - v3(a[f]));
        }
        Ok(acc / nfs as f64)
    };
    let mut cal = Vec::new();
    for s in 0..2 {
        let (kl, km) = (st.get(&mk.knee[s][0])?, st.get(&mk.knee[s][1])?);
        let (al_, am) = (st.get(&mk.ankle[s][0])?, st.get(&mk.ankle[s][1])?);
        let kjc = |f: usize| Ok(0.5 * (v3(kl[f]) + v3(km[f])));
        let ajc = |f: usize| Ok(0.5 * (v3(al_[f]) + v3(am[f])));
        let sign = if s == 0 { 1.0 } else { -1.0 };
        // knee / ankle axis points: centre + 0.05 m towards the right (lateral for the right leg)
        let kax = |f: usize| {
            Ok(0.5 * (v3(kl[f]) + v3(km[f])) + sign * 0.05 * (v3(kl[f]) - v3(km[f])).normalize())
        };
        let aax = |f: usize| {
            Ok(0.5 * (v3(al_[f]) + v3(am[f])) + sign * 0.05 * (v3(al_[f]) - v3(am[f])).normalize())
        };
        let k_thigh = mean_local(&mk.thigh_cluster[s], &kjc)?;
        let kax_thigh = mean_local(&mk.thigh_cluster[s], &kax)?;
        let k_shank = mean_local(&mk.shank_cluster[s], &kjc)?;
        let a_shank = mean_local(&mk.shank_cluster[s], &ajc)?;
        let aax_shank = mean_local(&mk.shank_cluster[s], &aax)?;
        let foot = [
            st.get(&mk.foot[s][0])?,
            st.get(&mk.foot[s][1])?,
            st.get(&mk.foot[s][2])?,
        ];
        let a_foot = {
            let mut acc = Vector3::zeros();
            for f in 0..nfs {
                let r = frame_xz(v3(foot[0][f]), v3(foot[1][f]), v3(foot[2][f]));
                acc += r.transpose() * (ajc(f)? - v3(foot[0][f]));
            }
            acc / nfs as f64
        };
        cal.push((k_thigh, kax_thigh, k_shank, a_shank, aax_shank, a_foot));
    }
    // ---- walking trial: filtered markers → landmarks ----
    let mut wlabels: Vec<&str> = vec![&mk.asis[0], &mk.asis[1], &mk.sacrum];
    for s in 0..2 {
        wlabels.extend(mk.thigh_cluster[s].iter().map(|x| x.as_str()));
        wlabels.extend(mk.shank_cluster[s].iter().map(|x| x.as_str()));
        wlabels.extend(mk.foot[s].iter().map(|x| x.as_str()));
    }
    let wt = prepared(walk, &wlabels, Some((opts.marker_cutoff_hz, opts.order)))?;
    let nf = walk.n_frames();
    // landmark indices: 0 RASIS 1 LASIS 2 SACR, per side s (base 3 + 7 s): HJC, KJC, AJC, HEEL, TOE, KAX, AAX
    let np = 3 + 14;
    let mut lm: Vec<Vec<[f64; 3]>> = vec![vec![[0.0; 3]; nf]; np];
    let (ra, la, sa) = (
        wt.get(&mk.asis[0])?,
        wt.get(&mk.asis[1])?,
        wt.get(&mk.sacrum)?,
    );
    for f in 0..nf {
        let (rp, o, w) = pelvis_frame(v3(ra[f]), v3(la[f]), v3(sa[f]));
        lm[0][f] = ra[f];
        lm[1][f] = la[f];
        lm[2][f] = sa[f];
        let hj = hjc_local(w);
        for s in 0..2 {
            let b = 3 + 7 * s;
            let (k_thigh, kax_thigh, k_shank, a_shank, aax_shank, a_foot) = cal[s];
            let tc = [
                wt.get(&mk.thigh_cluster[s][0])?,
                wt.get(&mk.thigh_cluster[s][1])?,
                wt.get(&mk.thigh_cluster[s][2])?,
            ];
            let sc = [
                wt.get(&mk.shank_cluster[s][0])?,
                wt.get(&mk.shank_cluster[s][1])?,
                wt.get(&mk.shank_cluster[s][2])?,
            ];
            let fc = [
                wt.get(&mk.foot[s][0])?,
                wt.get(&mk.foot[s][1])?,
                wt.get(&mk.foot[s][2])?,
            ];
            let rt = frame_xz(v3(tc[0][f]), v3(tc[1][f]), v3(tc[2][f]));
            let rs = frame_xz(v3(sc[0][f]), v3(sc[1][f]), v3(sc[2][f]));
            let rf = frame_xz(v3(fc[0][f]), v3(fc[1][f]), v3(fc[2][f]));
            let hjc = o + rp * hj[s];
            let kjc = 0.5 * ((v3(tc[0][f]) + rt * k_thigh) + (v3(sc[0][f]) + rs * k_shank));
            let ajc = 0.5 * ((v3(sc[0][f]) + rs * a_shank) + (v3(fc[0][f]) + rf * a_foot));
            let kax = v3(tc[0][f]) + rt * kax_thigh;
            let aax = v3(sc[0][f]) + rs * aax_shank;
            for (k, p) in [hjc, kjc, ajc, v3(fc[0][f]), v3(fc[1][f]), kax, aax]
                .iter()
                .enumerate()
            {
                lm[b + k][f] = [p.x, p.y, p.z];
            }
        }
    }
    // ---- kinematic consistency (seed 002 §4) ----
    use myodyn_kinematics::{make_consistent, ConsistencyOptions, Link, RigidBody};
    let mut links = Vec::new();
    let mut bodies = vec![RigidBody {
        points: vec![0, 1, 2, 3, 10],
    }];
    for s in 0..2 {
        let b = 3 + 7 * s;
        links.push(Link::new(b, b + 1)); // thigh
        links.push(Link::new(b + 1, b + 2)); // shank
        links.push(Link::new(b + 1, b + 5)); // knee axis point rigid with the knee centre
        links.push(Link::new(b, b + 5));
        links.push(Link::new(b + 2, b + 6)); // ankle axis point
        links.push(Link::new(b + 1, b + 6));
        bodies.push(RigidBody {
            points: vec![b + 2, b + 3, b + 4],
        }); // foot
    }
    let copts = ConsistencyOptions {
        solver: opts.consistency_solver,
        ..ConsistencyOptions::default()
    };
    let rep = make_consistent(&lm, &links, &bodies, &copts)?;
    let before = rep.before.iter().map(|l| l.range).fold(0.0, f64::max);
    let consistency_problem = myodyn_kinematics::ConsistencyProblem { points: lm, links, bodies, options: copts };
    let cl = &rep.points;
    let p = |i: usize, f: usize| v3(cl[i][f]);
    // ---- segment frames → minimal coordinates ----
    let mean_dist =
        |a: usize, b: usize| (0..nf).map(|f| (p(a, f) - p(b, f)).norm()).sum::<f64>() / nf as f64;
    let seg_frame = |prox: Vector3<f64>, dist: Vector3<f64>, lat: Vector3<f64>| {
        frame_yz(prox - dist, lat - dist)
    };
    let foot_frame =
        |ajc: Vector3<f64>, heel: Vector3<f64>, toe: Vector3<f64>| frame_xz(heel, toe, ajc);
    let mut frames: Vec<Vec<Matrix3<f64>>> = (0..7).map(|_| Vec::with_capacity(nf)).collect();
    let mut pel_origin = Vec::with_capacity(nf);
    for f in 0..nf {
        let (rp, o, _) = pelvis_frame(p(0, f), p(1, f), p(2, f));
        frames[0].push(rp);
        pel_origin.push(o);
        for s in 0..2 {
            let b = 3 + 7 * s;
            let sign = if s == 0 { 1.0 } else { -1.0 };
            // axis points lie to the right of the centres for both sides (see calibration)
            let _ = sign;
            frames[1 + 3 * s].push(seg_frame(
                p(b, f),
                p(b + 1, f),
                p(b + 5, f) - p(b + 1, f) + p(b + 1, f),
            ));
            frames[2 + 3 * s].push(seg_frame(p(b + 1, f), p(b + 2, f), p(b + 6, f)));
            frames[3 + 3 * s].push(foot_frame(p(b + 2, f), p(b + 3, f), p(b + 4, f)));
        }
    }
    // pelvis-frame constant positions
    let mut hip_local = [Vector3::zeros(); 2];
    let mut foot_pts = [(Vector3::zeros(), Vector3::zeros()); 2];
    for f in 0..nf {
        let rp = frames[0][f];
        for s in 0..2 {
            let b = 3 + 7 * s;
            hip_local[s] += rp.transpose() * (p(b, f) - pel_origin[f]) / nf as f64;
            let rf = frames[3 + 3 * s][f];
            foot_pts[s].0 += rf.transpose() * (p(b + 3, f) - p(b + 2, f)) / nf as f64;
            foot_pts[s].1 += rf.transpose() * (p(b + 4, f) - p(b + 2, f)) / nf as f64;
        }
    }
    let seq = Sequence::ZXY;
    let rel = |a: &Matrix3<f64>, b: &Matrix3<f64>| seq.angles(&(a.transpose() * b));
    // angles per joint [hip, knee, ankle] per side
    let mut ang = vec![vec![[0.0; 3]; nf]; 6];
    for f in 0..nf {
        for s in 0..2 {
            ang[3 * s][f] = rel(&frames[0][f], &frames[1 + 3 * s][f]);
            ang[3 * s + 1][f] = rel(&frames[1 + 3 * s][f], &frames[2 + 3 * s][f]);
            ang[3 * s + 2][f] = rel(&frames[2 + 3 * s][f], &frames[3 + 3 * s][f]);
        }
    }
    let mean_angle = |j: usize, k: usize| (0..nf).map(|f| ang[j][f][k]).sum::<f64>() / nf as f64;
    // ---- the model ----
    let mut specs = Vec::new();
    let base = body44_model(subject)?;
    let mut pelvis = base.bodies[0].spec.clone();
    // pelvis of the leg model: three points + vector (mid-ASIS origin, hips), lower-torso inertia
    pelvis.kind = BodyKind::ThreePointsOneVector;
    pelvis.point_j = hip_local[0];
    pelvis.point_k = hip_local[1];
    pelvis.vector_u = Vector3::new(1.0, 0.0, 0.0);
    pelvis.inertia.com =
        0.5 * (hip_local[0] + hip_local[1]) + Vector3::new(0.0, pelvis.inertia.com.y, 0.0);
    specs.push(pelvis);
    for s in 0..2 {
        let b = 3 + 7 * s;
        let geo = LegGeometry {
            thigh: mean_dist(b, b + 1),
            shank: mean_dist(b + 1, b + 2),
            heel: foot_pts[s].0,
            toe: foot_pts[s].1,
        };
        let side = if s == 0 { "r" } else { "l" };
        let kl = [0.0, mean_angle(3 * s + 1, 1), mean_angle(3 * s + 1, 2)];
        let alk = [0.0, 0.0, mean_angle(3 * s + 2, 2)];
        legs_into(
            &mut specs,
            side,
            0.0,
            subject.mass_kg,
            &geo,
            hip_local[s],
            kl,
            alk,
        );
    }
    let model = Model::new(specs, gravity)?;
    // ---- z(t), unwrapped, differentiated ----
    let ndof = model.n_dof;
    let mut zc: Vec<Vec<f64>> = vec![vec![0.0; nf]; ndof];
    for f in 0..nf {
        let o = pel_origin[f];
        let a0 = seq.angles(&frames[0][f]);
        let mut z = vec![o.x, o.y, o.z, a0[0], a0[1], a0[2]];
        for s in 0..2 {
            let h = ang[3 * s][f];
            z.extend_from_slice(&h);
            z.push(ang[3 * s + 1][f][0]);
            z.push(ang[3 * s + 2][f][0]);
            z.push(ang[3 * s + 2][f][1]);
        }
        for (k, v) in z.into_iter().enumerate() {
            zc[k][f] = v;
        }
    }
    let (zd, zdd) = unwrap_and_differentiate(&mut zc, 1.0 / walk.rate_hz);
    // ---- ground reactions at marker times ----
    let time = walk.time.clone();
    let mut grf: [Vec<Option<ExternalLoad>>; 2] = [vec![None; nf], vec![None; nf]];
    for ff in forces {
        if ff.side > 1
            || ff.time.len() < 2
            || ff.force.len() != ff.time.len()
            || ff.point.len() != ff.time.len()
            || ff.torque.len() != ff.time.len()
        {
            return Err(Natural3dError::Loads { file: ff.source.clone(), reason: "foot force: side must be 0 or 1 and time/force/point/torque of equal length ≥ 2".into() });
        }
        let fs = 1.0 / ((ff.time[ff.time.len() - 1] - ff.time[0]) / (ff.time.len() - 1) as f64);
        let filt = |get: &dyn Fn(usize, usize) -> f64, what: &str| {
            lowpass_xyz(
                ff.time.len(),
                get,
                fs,
                opts.grf_cutoff_hz,
                opts.order,
                &|| format!("{} {what}", ff.source.display()),
            )
        };
        let fcols = filt(&|i, a| ff.force[i][a], "force")?;
        let tcols = filt(&|i, a| ff.torque[i][a], "torque")?;
        let foot_body = 3 + 3 * ff.side;
        for f in 0..nf {
            let t = time[f];
            let Ok(i) = ff
                .time
                .binary_search_by(|x| x.partial_cmp(&t).unwrap())
                .or_else(|i| {
                    if i > 0 && i < ff.time.len() {
                        Ok(i - 1)
                    } else {
                        Err(())
                    }
                })
            else {
                continue;
            };
            let j = (i + 1).min(ff.time.len() - 1);
            let w = if j > i {
                (t - ff.time[i]) / (ff.time[j] - ff.time[i])
            } else {
                0.0
            };
            let lerp = |c: &Vec<f64>| c[i] * (1.0 - w) + c[j] * w;
            let force = Vector3::new(lerp(&fcols[0]), lerp(&fcols[1]), lerp(&fcols[2]));
            // raw (unfiltered) vertical force decides contact; the CoP is only meaningful then
            let raw_v = ff.force[i][vert] * (1.0 - w) + ff.force[j][vert] * w;
            if raw_v.abs() < opts.contact_threshold_n
                || force[vert].abs() < opts.contact_threshold_n
            {
                continue;
            }
            let point = v3(ff.point[i]) * (1.0 - w) + v3(ff.point[j]) * w;
            let moment = Vector3::new(lerp(&tcols[0]), lerp(&tcols[1]), lerp(&tcols[2]));
            grf[ff.side][f] = Some(ExternalLoad {
                body: foot_body,
                force,
                point,
                moment,
            });
        }
    }
    // ---- inverse dynamics per frame ----
    let mut data = Data::new(&model);
    let mut kin = FrameKinematics::new(&model, &zc, &zd, &zdd);
    let sides = ["r", "l"];
    let mut moment_columns = Vec::new();
    let mut angle_columns = Vec::new();
    let mut reaction_columns = Vec::new();
    let joint_axes = [
        ("hip", ["flexion", "adduction", "rotation"]),
        ("knee", ["flexion", "adduction", "rotation"]),
        ("ankle", ["dorsiflexion", "inversion", "rotation"]),
    ];
    // sign that turns θ_k into the documented anatomical sense, per (side, joint, axis)
    let anat_sign = |s: usize, j: usize, k: usize| -> f64 {
        let left = s == 1;
        match (j, k) {
            (1, 0) => -1.0, // knee flexion = −θ1
            (2, 1) => {
                if left {
                    1.0
                } else {
                    -1.0
                }
            } // inversion
            (_, 0) => 1.0,
            (_, _) => {
                if left {
                    -1.0
                } else {
                    1.0
                }
            } // adduction / internal rotation
        }
    };
    for s in 0..2 {
        for (jn, axes) in &joint_axes {
            for a in axes {
                moment_columns.push(format!("{jn}_{}_{a}", sides[s]));
                angle_columns.push(format!("{jn}_{}_{a}_deg", sides[s]));
            }
            for c in ["fx", "fy", "fz"] {
                reaction_columns.push(format!("{jn}_{}_{c}", sides[s]));
            }
        }
    }
    push_residual_columns(&mut reaction_columns, "pelvis");
    let mut moments = vec![vec![0.0; nf]; moment_columns.len()];
    let mut angles = vec![vec![0.0; nf]; angle_columns.len()];
    let mut reactions = vec![vec![0.0; nf]; reaction_columns.len()];
    let mut loads: Vec<ExternalLoad> = Vec::with_capacity(2);
    let mut model_pts: Vec<Vec<Vector3<f64>>> = (0..8).map(|_| Vec::with_capacity(nf)).collect();
    let mut rms_acc = 0.0;
    for f in 0..nf {
        kin.natural_at(&model, f);
        let motions = &kin.motions;
        loads.clear();
        for s in 0..2 {
            if let Some(l) = grf[s][f] {
                loads.push(l);
            }
        }
        inverse_dynamics(&model, &mut data, &kin.q, &kin.qd, &kin.qdd, &loads, f)?;
        for s in 0..2 {
            for j in 0..3 {
                record_joint(
                    &data.joints[1 + 3 * s + j],
                    |k| anat_sign(s, j, k),
                    9 * s + 3 * j,
                    f,
                    &mut moments,
                    &mut angles,
                    &mut reactions,
                );
            }
            // model points for the length check and landmark fit
            let b = 3 + 7 * s;
            let th = &motions[1 + 3 * s];
            let sh = &motions[2 + 3 * s];
            let ft = &motions[3 + 3 * s];
            let heel = ft.origin + ft.rot * foot_pts[s].0;
            let toe = ft.origin + ft.rot * foot_pts[s].1;
            for (k, (mp, li)) in [
                (th.origin, b),
                (sh.origin, b + 1),
                (ft.origin, b + 2),
                (heel, b + 3),
            ]
            .iter()
            .enumerate()
            {
                model_pts[4 * s + k].push(*mp);
                rms_acc += (mp - p(*li, f)).norm_squared();
            }
            let _ = toe;
        }
        record_residual(&data.joints[0], 18, f, &mut reactions);
    }
    let range = |a: &Vec<Vector3<f64>>, b: &Vec<Vector3<f64>>| {
        spread(
            &a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).norm())
                .collect::<Vec<f64>>(),
        )
    };
    let mut after = 0.0f64;
    for s in 0..2 {
        after = after.max(range(&model_pts[4 * s], &model_pts[4 * s + 1]));
        after = after.max(range(&model_pts[4 * s + 1], &model_pts[4 * s + 2]));
        after = after.max(range(&model_pts[4 * s + 2], &model_pts[4 * s + 3]));
    }
    Ok(LegsResult {
        model,
        time,
        moment_columns,
        moments,
        reaction_columns,
        reactions,
        angle_columns,
        angles,
        length_variation_before: before,
        length_variation_after: after,
        landmark_rms_m: (rms_acc / (8 * nf) as f64).sqrt(),
        mass_kg: subject.mass_kg,
        consistent_landmarks: rep.points,
        consistency_fallback_frames: rep.fallback_frames,
        consistency_problem,
    })
}

/// Ground reactions from an OpenSim ExternalLoads file and its data file: each force is put on
/// the right foot if its `applied_to_body` ends in `_r`, on the left if in `_l`.
///
/// # Errors
/// Unreadable files, missing columns, a body that is neither side.
pub fn foot_forces_from_external_loads(xml: &Path, mot: &Path) -> Result<Vec<FootForce>> {
    let el = myodyn_mocap::external_loads::read(xml)?;
    let data = myodyn_mocap::sto::read(mot)?;
    let cols = el.resolve(&data)?;
    let mut out = Vec::new();
    for (f, c) in el.forces.iter().zip(cols) {
        let side = if f.applied_to_body.ends_with("_r") {
            0
        } else if f.applied_to_body.ends_with("_l") {
            1
        } else {
            return Err(Natural3dError::Loads {
                file: xml.into(),
                reason: format!(
                    "external force '{}' acts on '{}', expected a body ending in _r or _l",
                    f.name, f.applied_to_body
                ),
            });
        };
        let n = data.n_rows();
        let get = |idx: Option<[usize; 3]>| -> Vec<[f64; 3]> {
            (0..n)
                .map(|i| {
                    idx.map(|c| {
                        [
                            data.columns[c[0]][i],
                            data.columns[c[1]][i],
                            data.columns[c[2]][i],
                        ]
                    })
                    .unwrap_or([0.0; 3])
                })
                .collect()
        };
        out.push(FootForce {
            side,
            time: data.time.clone(),
            force: get(Some(c.force)),
            point: get(c.point),
            torque: get(c.torque),
            source: mot.into(),
        });
    }
    Ok(out)
}

/// Writes `joint_moments.csv` (N·m), `joint_moments_per_kg.csv` (N·m/kg),
/// `joint_reactions.csv` (N), `joint_reactions_per_bw.csv` (body weights), `joint_angles.csv`
/// (deg) and `summary.json` (with `segment_length_variation_m: {before, after}`) into `dir`.
///
/// # Errors
/// [`Natural3dError::Io`] naming the file.
pub fn write_outputs(r: &LegsResult, dir: &Path) -> Result<()> {
    let t = Tables {
        time: &r.time,
        moment_columns: &r.moment_columns,
        moments: &r.moments,
        reaction_columns: &r.reaction_columns,
        reactions: &r.reactions,
        angle_columns: &r.angle_columns,
        angles: &r.angles,
        mass_kg: r.mass_kg,
    };
    write_tables(&t, dir)?;
    let summary = serde_json::json!({
        "model": "body44 lower-limb part (pelvis, thighs, shanks, feet; 18 DOF)",
        "frames": r.time.len(),
        "mass_kg": r.mass_kg,
        "segment_length_variation_m": { "before": r.length_variation_before, "after": r.length_variation_after },
        "landmark_rms_m": r.landmark_rms_m,
        "peak_abs_moment_n_m_per_kg": peak_moments_per_kg(&t),
    });
    write_summary(dir, &summary)
}
