//! Issue 13 item 5: the jump models' landmark maps. The c3d.org jump (Helen Hayes labels) with
//! its labels rewritten to Plug-in Gait's (VSAC → SACR, R.TO → RTOE, the medial knee and ankle
//! markers → CGM 2's RKNM / RMED, ...) runs with `[markers] preset = "plug_in_gait"` and gives
//! the same tables as the original with the default preset; the map's errors name the keys.
use myodyn_analysis::marker_map::{MarkerMap, BODY12_KEYS, BODY44_KEYS};
use myodyn_analysis::{runner, study::Study};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn jump_file() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/jump/vertical_jump_sample_jump2.c3d"));
    if p.exists() {
        Some(p)
    } else {
        println!("SKIPPED (data absent): {}", p.display());
        None
    }
}

/// The jump file with the 4-character labels at these 0-based POINT:LABELS indices replaced
/// (the label array is stored contiguously, 4 characters a label, starting "THEAFHEARHEA").
fn relabelled(src: &Path, dst: &Path, changes: &[(usize, &str, &str)]) {
    let mut b = std::fs::read(src).unwrap();
    let start = b.windows(12).position(|w| w == b"THEAFHEARHEA").expect("the jump's label array");
    assert!(b[start + 12..].windows(12).all(|w| w != b"THEAFHEARHEA"), "one label array");
    for &(i, from, to) in changes {
        let at = start + 4 * i;
        assert_eq!(&b[at..at + 4], from.as_bytes(), "label {i}");
        b[at..at + 4].copy_from_slice(to.as_bytes());
    }
    std::fs::write(dst, b).unwrap();
}

/// Plug-in Gait spelling of the jump's Helen Hayes markers (the file's label order).
const TO_PIG: &[(usize, &str, &str)] = &[(12, "VSAC", "SACR"), (15, "RKNE", "RKNM"), (18, "RANK", "RMED"), (20, "R.TO", "RTOE"), (23, "LKNE", "LKNM"), (26, "LANK", "LMED"), (28, "L.TO", "LTOE")];

fn study(model: &str, c3d: &Path, markers_extra: &str) -> String {
    let f = c3d.display();
    let forces = if model == "body44" { "plate_right_foot = 2\nplate_left_foot = 1\ncutoff_hz = 6.0\n" } else { "remove_flight_offset = true\noffset_detect_n = 60.0\n" };
    format!("[model]\nbuiltin = \"{model}\"\n[markers]\nfile = \"{f}\"\ncutoff_hz = 6.0\n{markers_extra}\n[forces]\nfile = \"{f}\"\nthreshold_n = 20.0\n{forces}")
}

fn run(dir: &Path, name: &str, text: &str) -> myodyn_analysis::Result<PathBuf> {
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    let out = dir.join(name);
    Study::load(&p).and_then(|s| runner::run(&s, &p, &out, None)).map(|_| out)
}

fn csv_tables(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().to_string(), std::fs::read(&p).unwrap()))
        .collect()
}

#[test]
fn map_errors_name_the_keys() {
    let none = BTreeMap::new();
    let e = MarkerMap::resolve(Some("vicon"), &none, BODY12_KEYS, "body12", Path::new("s.toml")).unwrap_err().to_string();
    assert!(e.contains("\"vicon\"") && e.contains("\"plug_in_gait\""), "{e}");
    // Plug-in Gait has no head-midline or wrist-centre marker: those keys are listed
    let e = MarkerMap::resolve(Some("plug_in_gait"), &none, BODY12_KEYS, "body12", Path::new("s.toml")).unwrap_err().to_string();
    assert!(e.contains("head_top") && e.contains("r_wrist") && e.contains("l_wrist") && e.contains("landmarks"), "{e}");
    let e = MarkerMap::resolve(Some("plug_in_gait"), &none, BODY44_KEYS, "body44", Path::new("s.toml")).unwrap_err().to_string();
    assert!(e.contains("head_front") && e.contains("head_rear"), "{e}");
    let bad: BTreeMap<String, String> = [("pelvis".to_string(), "SACR".to_string())].into();
    let e = MarkerMap::resolve(None, &bad, BODY12_KEYS, "body12", Path::new("s.toml")).unwrap_err().to_string();
    assert!(e.contains("'pelvis'") && e.contains("sacrum"), "{e}");
    // the default map is today's labels
    let hh = MarkerMap::helen_hayes(BODY12_KEYS);
    assert!(hh.is_default(BODY12_KEYS));
    assert_eq!(hh.get("RKNE"), Some(("RKNE", Some("R.Knee"))));
    assert_eq!(hh.get("VSAC"), Some(("VSAC", None)));
    let pig = MarkerMap::resolve(Some("plug_in_gait"), &[("head_top".to_string(), "THEA".to_string()), ("r_wrist".to_string(), "RWRA".to_string()), ("l_wrist".to_string(), "LWRA".to_string())].into(), BODY12_KEYS, "body12", Path::new("s.toml")).unwrap();
    assert_eq!(pig.get("VSAC"), Some(("SACR", None)));
    assert_eq!(pig.get("RWRI"), Some(("RWRA", None)));
    assert!(!pig.is_default(BODY12_KEYS));
}

#[test]
fn body12_with_plug_in_gait_labels_gives_the_helen_hayes_tables() {
    let Some(src) = jump_file() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let pig_file = d.join("jump_pig.c3d");
    relabelled(&src, &pig_file, TO_PIG);
    let hh = run(d, "hh", &study("body12", &src, "")).unwrap();
    // the preset alone cannot place the head top and the wrists
    let e = run(d, "pig_bare", &study("body12", &pig_file, "preset = \"plug_in_gait\"")).unwrap_err().to_string();
    assert!(e.contains("head_top") && e.contains("r_wrist"), "{e}");
    // with the default (Helen Hayes) preset the relabelled file says which landmark is missing
    let e = run(d, "hh_on_pig", &study("body12", &pig_file, "")).unwrap_err().to_string();
    assert!(e.contains("VSAC") && e.contains("sacrum") && e.contains("landmarks"), "{e}");
    let pig = run(d, "pig", &study("body12", &pig_file, "preset = \"plug_in_gait\"\nlandmarks = { head_top = \"THEA\", r_wrist = \"RWRI\", l_wrist = \"LWRI\" }")).unwrap();
    let (a, b) = (csv_tables(&hh), csv_tables(&pig));
    assert!(a.len() >= 5 && a.contains_key("joint_moments.csv"), "{:?}", a.keys());
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (k, v) in &a {
        assert!(v == &b[k], "{k} differs between the Helen Hayes and the Plug-in Gait labels");
    }
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(pig.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["marker_map"]["preset"], "plug_in_gait");
    assert_eq!(s["marker_map"]["landmarks"]["sacrum"], "SACR");
    // the default run's summary does not list the (documented) default map
    let s: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(hh.join("summary.json")).unwrap()).unwrap();
    assert!(s.get("marker_map").is_none());
}

#[test]
fn body44_with_plug_in_gait_labels_gives_the_helen_hayes_tables() {
    let Some(src) = jump_file() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let pig_file = d.join("jump_pig.c3d");
    relabelled(&src, &pig_file, TO_PIG);
    let hh = run(d, "hh", &study("body44", &src, "")).unwrap();
    let pig = run(d, "pig", &study("body44", &pig_file, "preset = \"plug_in_gait\"\nlandmarks = { head_top = \"THEA\", head_front = \"FHEA\", head_rear = \"RHEA\", r_wrist = \"RWRI\", l_wrist = \"LWRI\" }")).unwrap();
    let (a, b) = (csv_tables(&hh), csv_tables(&pig));
    assert!(a.contains_key("joint_moments.csv"), "{:?}", a.keys());
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    for (k, v) in &a {
        assert!(v == &b[k], "{k} differs between the Helen Hayes and the Plug-in Gait labels");
    }
}
