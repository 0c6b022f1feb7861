//! Landmark maps of the C3D jump models (body12, body44): which file label stands for which
//! marker the model uses, from a preset (`[markers] preset = "helen_hayes"` (default) or
//! `"plug_in_gait"`) with `[markers] landmarks = { key = "LABEL" }` overriding or completing it.
//!
//! The keys name the anatomical point (`r_asis`, `sacrum`, `r_knee`, `r_knee_medial`, `head_top`
//! ...). Helen Hayes labels are Motion Analysis' (as in the c3d.org jump: `VSAC`, `R.TO`, the
//! medial knee and ankle markers sharing `RKNE` / `RANK` with the lateral ones and told apart by
//! their descriptions `R.Knee.Medial`, `R.Ankle.Medial`). Plug-in Gait labels are Vicon's
//! (`SACR`, `RTOE`, ...), with CGM 2's `RKNM` / `RMED` for the medial knee and ankle, which
//! Plug-in Gait itself does not place; Plug-in Gait has no marker on the top, front or rear of
//! the head midline (its four head markers are left/right, front/back) and none on the wrist
//! centre (`RWRA` and `RWRB` straddle it), so those keys must be given in `landmarks` with that
//! preset (the error lists them).

use crate::Result;
use myodyn_mocap::c3d::C3d;
use std::collections::BTreeMap;
use std::path::Path;

/// One landmark: its key, the name the model's code uses for it, and the preset labels
/// (label, description that picks one of several markers with that label).
struct Entry {
    key: &'static str,
    internal: &'static str,
    helen_hayes: (&'static str, Option<&'static str>),
    plug_in_gait: Option<&'static str>,
}

const fn en(key: &'static str, internal: &'static str, hh: &'static str, hh_desc: Option<&'static str>, pig: Option<&'static str>) -> Entry {
    Entry { key, internal, helen_hayes: (hh, hh_desc), plug_in_gait: pig }
}

/// Every landmark of the jump models; `internal` is the label body12's code and natural3d's
/// `JumpMarkers` were written with.
const ENTRIES: &[Entry] = &[
    en("head_top", "THEA", "THEA", None, None),
    en("head_front", "FHEA", "FHEA", None, None),
    en("head_rear", "RHEA", "RHEA", None, None),
    en("r_shoulder", "RSHO", "RSHO", None, Some("RSHO")),
    en("l_shoulder", "LSHO", "LSHO", None, Some("LSHO")),
    en("r_elbow", "RELB", "RELB", None, Some("RELB")),
    en("l_elbow", "LELB", "LELB", None, Some("LELB")),
    en("r_wrist", "RWRI", "RWRI", None, None),
    en("l_wrist", "LWRI", "LWRI", None, None),
    en("r_asis", "RASI", "RASI", None, Some("RASI")),
    en("l_asis", "LASI", "LASI", None, Some("LASI")),
    en("sacrum", "VSAC", "VSAC", None, Some("SACR")),
    en("r_knee", "RKNE", "RKNE", Some("R.Knee"), Some("RKNE")),
    en("l_knee", "LKNE", "LKNE", Some("L.Knee"), Some("LKNE")),
    en("r_knee_medial", "RKNE.M", "RKNE", Some("R.Knee.Medial"), Some("RKNM")),
    en("l_knee_medial", "LKNE.M", "LKNE", Some("L.Knee.Medial"), Some("LKNM")),
    en("r_ankle", "RANK", "RANK", Some("R.Ankle"), Some("RANK")),
    en("l_ankle", "LANK", "LANK", Some("L.Ankle"), Some("LANK")),
    en("r_ankle_medial", "RANK.M", "RANK", Some("R.Ankle.Medial"), Some("RMED")),
    en("l_ankle_medial", "LANK.M", "LANK", Some("L.Ankle.Medial"), Some("LMED")),
    en("r_heel", "RHEE", "RHEE", None, Some("RHEE")),
    en("l_heel", "LHEE", "LHEE", None, Some("LHEE")),
    en("r_toe", "R.TO", "R.TO", None, Some("RTOE")),
    en("l_toe", "L.TO", "L.TO", None, Some("LTOE")),
];

/// The keys body12 uses.
pub const BODY12_KEYS: &[&str] = &[
    "head_top", "r_shoulder", "l_shoulder", "r_elbow", "r_wrist", "r_asis", "l_asis", "sacrum", "r_knee", "r_ankle", "r_heel", "r_toe", "l_heel", "l_toe", "l_knee", "l_ankle", "l_elbow", "l_wrist",
];

/// The keys body44 uses.
pub const BODY44_KEYS: &[&str] = &[
    "r_asis", "l_asis", "sacrum", "r_knee", "r_knee_medial", "r_ankle", "r_ankle_medial", "r_heel", "r_toe", "l_knee", "l_knee_medial", "l_ankle", "l_ankle_medial", "l_heel", "l_toe",
    "r_shoulder", "r_elbow", "r_wrist", "l_shoulder", "l_elbow", "l_wrist", "head_top", "head_front", "head_rear",
];

/// The preset names `[markers] preset` takes.
pub const PRESETS: [&str; 2] = ["helen_hayes", "plug_in_gait"];

/// A resolved map: per key, (the model's internal name, file label, description).
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerMap {
    /// `(key, internal name, label, description)` in the order of the model's keys.
    pub entries: Vec<(String, String, String, Option<String>)>,
    /// The preset used.
    pub preset: String,
}

impl MarkerMap {
    /// (label, description) of the internal name, if mapped.
    pub fn get(&self, internal: &str) -> Option<(&str, Option<&str>)> {
        self.entries.iter().find(|e| e.1 == internal).map(|e| (e.2.as_str(), e.3.as_deref()))
    }

    /// summary.json → `landmarks`: key → label (and description).
    pub fn describe(&self) -> serde_json::Value {
        serde_json::json!({"preset": self.preset, "landmarks": self.entries.iter().map(|e| (e.0.clone(), match &e.3 {
            Some(d) => serde_json::json!({"label": e.2, "description": d}),
            None => serde_json::json!(e.2),
        })).collect::<serde_json::Map<_, _>>()})
    }

    /// Is this the default map (Helen Hayes, no overrides)?
    pub fn is_default(&self, keys: &[&str]) -> bool {
        *self == Self::helen_hayes(keys)
    }

    /// Labels as the file spells them: a label the file does not have is matched against the
    /// file's labels without their Vicon subject prefix (`Matt:RASI` for `RASI`); the matches are
    /// returned (key, given label, file label) for summary.json.
    ///
    /// # Errors
    /// A label found under several subject prefixes (give the prefixed label).
    pub fn spell_for(&mut self, c: &C3d) -> Result<Vec<(String, String, String)>> {
        let mut matched = Vec::new();
        for (key, _, label, _) in self.entries.iter_mut() {
            if !c.points_labelled(label).is_empty() {
                continue;
            }
            let mut fits: Vec<&str> = c.point_file_labels.iter().map(|l| l.trim()).filter(|l| myodyn_lab::presets::strip_subject(l) == label.trim()).collect();
            fits.sort_unstable();
            fits.dedup();
            match fits.as_slice() {
                [] => {}
                [one] => {
                    matched.push((key.clone(), label.clone(), one.to_string()));
                    *label = one.to_string();
                }
                many => bail!(Study, "{}: landmark '{key}' = \"{label}\": the file has it for several subjects ({}); give the prefixed label in [markers] landmarks", c.source.display(), many.join(", ")),
            }
        }
        Ok(matched)
    }

    /// The Helen Hayes map of `keys` (today's default).
    pub fn helen_hayes(keys: &[&str]) -> MarkerMap {
        Self::resolve(None, &BTreeMap::new(), keys, "body12", Path::new("")).expect("the Helen Hayes preset maps every key")
    }

    /// `(preset, landmarks overrides, the model's keys) => (map)`.
    ///
    /// # Errors
    /// An unknown preset or key (the accepted ones listed), or keys the preset has no label
    /// for and `landmarks` does not give (listed).
    pub fn resolve(preset: Option<&str>, overrides: &BTreeMap<String, String>, keys: &[&str], model: &str, path: &Path) -> Result<MarkerMap> {
        let preset = preset.unwrap_or("helen_hayes");
        if !PRESETS.contains(&preset) {
            bail!(Study, "{}: [markers] preset = \"{preset}\": expected one of {}", path.display(), PRESETS.map(|p| format!("\"{p}\"")).join(", "));
        }
        for k in overrides.keys() {
            if !keys.contains(&k.as_str()) {
                bail!(Study, "{}: [markers] landmarks: builtin = \"{model}\" has no landmark '{k}'; its landmarks are: {}", path.display(), keys.join(", "));
            }
        }
        let mut entries = Vec::new();
        let mut missing = Vec::new();
        for &k in keys {
            let e = ENTRIES.iter().find(|e| e.key == k).expect("every model key has an entry");
            let (label, desc) = match overrides.get(k) {
                Some(l) => (l.clone(), None),
                None if preset == "helen_hayes" => (e.helen_hayes.0.to_string(), e.helen_hayes.1.map(str::to_string)),
                None => match e.plug_in_gait {
                    Some(l) => (l.to_string(), None),
                    None => {
                        missing.push(k);
                        continue;
                    }
                },
            };
            entries.push((k.to_string(), e.internal.to_string(), label, desc));
        }
        if !missing.is_empty() {
            bail!(Study, "{}: [markers] preset = \"{preset}\" has no marker for {} (Plug-in Gait places none on the head midline or the wrist centre); give them in [markers] landmarks, e.g. landmarks = {{ {} = \"<label>\" }}", path.display(), missing.join(", "), missing[0]);
        }
        Ok(MarkerMap { entries, preset: preset.to_string() })
    }
}
