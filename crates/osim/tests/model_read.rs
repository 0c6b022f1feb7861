//! Reading .osim files: the gait model's contents, warnings, and errors on bad input.
use myodyn_osim::{JointKind, MotionType, MuscleKind, OsimError, OsimModel, PathPointKind};
use std::path::PathBuf;

#[test]
fn gait_model_contents() {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/opensim-gait10dof18musc/subject01.osim"
    ));
    if !p.exists() {
        println!("SKIPPED (data absent): {}", p.display());
        return;
    }
    let m = OsimModel::from_file(&p).unwrap();
    assert_eq!(m.bodies.len(), 13); // ground + 12
    assert_eq!(m.joints.len(), 12);
    assert_eq!(m.coordinates.len(), 10);
    assert!(
        (m.total_mass() - 72.6).abs() < 0.1,
        "mass {}",
        m.total_mass()
    );
    assert_eq!(m.markers.len(), 39);
    assert_eq!(m.muscles.len(), 18);
    assert!(m
        .muscles
        .iter()
        .all(|x| x.kind == MuscleKind::Millard2012Equilibrium));
    let knee = m.joints.iter().find(|j| j.name == "knee_r").unwrap();
    assert_eq!(knee.kind, JointKind::Custom);
    let kc = m.coordinate_index("knee_angle_r").unwrap();
    assert_eq!(knee.axes[3].coordinate, Some(kc));
    assert_eq!(m.coordinates[kc].motion_type, MotionType::Rotational);
    assert_eq!(
        m.coordinates[m.coordinate_index("pelvis_tx").unwrap()].motion_type,
        MotionType::Translational
    );
    // translation2 of the knee = 1.14724 × SimmSpline; at knot x=-0.523599, y=-0.399.
    #[allow(clippy::approx_constant, reason = "a knot of the .osim file as written, not π/6")]
    let v = knee.axes[4].function.value(-0.523599);
    assert!((v - 1.14724 * -0.399).abs() < 1e-12, "{v}");
    let rf = m.muscles.iter().find(|x| x.name == "rect_fem_r").unwrap();
    assert!(rf
        .path
        .iter()
        .any(|p| matches!(p.kind, PathPointKind::Conditional { .. })));
    assert!(rf
        .path
        .iter()
        .any(|p| matches!(p.kind, PathPointKind::Moving { .. })));
    assert!(rf
        .params
        .contains_key("ActiveForceLengthCurve.minimum_value"));
    assert!((m.gravity.y + 9.80665).abs() < 1e-12);
    for w in &m.warnings {
        println!("warning: {w}");
    }
}

fn wrap(body: &str) -> String {
    format!(
        r#"<?xml version="1.0"?><OpenSimDocument Version="40000"><Model name="t">{body}</Model></OpenSimDocument>"#
    )
}

const BODY: &str = r#"<BodySet><objects><Body name="b"><mass>1</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia>
<WrapObjectSet><objects><WrapCylinder name="cyl"/></objects></WrapObjectSet></Body></objects></BodySet>"#;

#[test]
fn unsupported_joint_is_an_error_naming_element_and_line() {
    let xml = wrap(&format!(
        r#"{BODY}
<JointSet><objects>
<BallJoint name="ball"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame></BallJoint>
</objects></JointSet>"#
    ));
    let e = OsimModel::from_str_named(&xml, "t.osim").unwrap_err();
    match &e {
        OsimError::Unsupported {
            element,
            name,
            line,
            ..
        } => {
            assert_eq!(element, "BallJoint");
            assert_eq!(name, "ball");
            assert_eq!(*line, 4);
        }
        other => panic!("unexpected {other}"),
    }
    assert!(e.to_string().contains("t.osim:4"), "{e}");
}

#[test]
fn wrap_objects_and_other_forces_are_warnings() {
    let xml = wrap(&format!(
        r#"{BODY}
<JointSet><objects><WeldJoint name="w"><socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/b</socket_child_frame></WeldJoint></objects></JointSet>
<ForceSet><objects><PointToPointSpring name="spr"/></objects></ForceSet>
<ProbeSet><objects><JointInternalPowerProbe name="probe"/></objects></ProbeSet>"#
    ));
    let m = OsimModel::from_str_named(&xml, "t.osim").unwrap();
    let names: Vec<_> = m
        .warnings
        .iter()
        .map(|w| (w.element.as_str(), w.name.as_str()))
        .collect();
    assert!(m.wrap_objects.iter().any(|w| w.name == "cyl") && !names.contains(&("WrapCylinder", "cyl")), "{names:?}");
    assert!(names.contains(&("JointInternalPowerProbe", "probe")), "{names:?}");
    // A force element that would change ID and SO is not a mere warning: the analyses
    // refuse the model, naming it.
    assert_eq!(m.blockers.len(), 1);
    let e = m.check_supported(myodyn_osim::Analysis::InverseDynamics).unwrap_err().to_string();
    assert!(e.contains("<PointToPointSpring> 'spr'") && e.contains("not supported"), "{e}");
}

#[test]
fn malformed_numbers_and_versions_are_errors() {
    let xml = wrap(
        r#"<BodySet><objects><Body name="b"><mass>heavy</mass><mass_center>0 0 0</mass_center><inertia>1 1 1 0 0 0</inertia></Body></objects></BodySet>"#,
    );
    let e = OsimModel::from_str_named(&xml, "t.osim")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'heavy' is not a number") && e.contains("mass"),
        "{e}"
    );
    let old = r#"<?xml version="1.0"?><OpenSimDocument Version="30000"><Model name="t"/></OpenSimDocument>"#;
    assert!(matches!(
        OsimModel::from_str_named(old, "o.osim"),
        Err(OsimError::Unsupported { .. })
    ));
    assert!(matches!(
        OsimModel::from_str_named("<a>", "x.osim"),
        Err(OsimError::Xml { .. })
    ));
    let unjointed = wrap(BODY);
    let e = OsimModel::from_str_named(&unjointed, "t.osim")
        .unwrap_err()
        .to_string();
    assert!(e.contains("has no joint"), "{e}");
}
