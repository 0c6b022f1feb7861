//! Marker-set presets as data: which file label stands for which anatomical landmark.
//!
//! A preset lists, per landmark and side, the labels that name it in that marker set, in order
//! of preference. Labels are matched case-insensitively and with any subject prefix removed
//! (Vicon writes `A22:RKNE` for subject `A22`); [`Preset::resolve`] returns the label as the
//! file spells it, so it can be passed straight to `MarkerSet::index_of`.
//!
//! Sources of the label sets: Vicon's Plug-in Gait product guide (lower body LASI, RASI, LPSI,
//! RPSI or SACR, LTHI, LKNE, LTIB, LANK, LHEE, LTOE; upper body LFHD, LBHD, LSHO, LELB, LWRI...),
//! Motion Analysis' Helen Hayes set as written in the c3d.org jump sample (RASI, LASI, VSAC,
//! RTHI, RKNE, RSHA, RANK, RHEE, R.TO; head THEA/FHEA/RHEA = top/front/rear of the head, so
//! `RHEA` is *not* a right-side marker), and pyCGM2's CGM 2.4 outputs (`LHJC_CGM_2.4`,
//! `LKJC_CGM_2.4`, `LAJC_CGM_2.4`, virtual joint centres) on top of the Plug-in Gait markers.

/// Body side of a landmark.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// Left.
    Left,
    /// Right.
    Right,
    /// On the midline (sacrum, head top).
    Centre,
}

impl Side {
    /// `"left"`, `"right"` or `"centre"`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Left => "left",
            Side::Right => "right",
            Side::Centre => "centre",
        }
    }
}

/// Anatomical landmark (or virtual joint centre) a marker stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Landmark {
    /// Anterior superior iliac spine.
    Asis,
    /// Posterior superior iliac spine (or the sacrum marker on the midline).
    Psis,
    /// Sacrum (midline).
    Sacrum,
    /// Thigh wand / marker.
    Thigh,
    /// Lateral femoral epicondyle.
    Knee,
    /// Tibia (shank) wand / marker.
    Tibia,
    /// Lateral malleolus.
    Ankle,
    /// Calcaneus.
    Heel,
    /// Toe (second metatarsal head in Plug-in Gait).
    Toe,
    /// Acromion.
    Shoulder,
    /// Lateral humeral epicondyle.
    Elbow,
    /// Wrist.
    Wrist,
    /// Head.
    Head,
    /// Virtual hip joint centre.
    HipCentre,
    /// Virtual knee joint centre.
    KneeCentre,
    /// Virtual ankle joint centre.
    AnkleCentre,
}

/// One landmark of a preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PresetEntry {
    /// Landmark.
    pub landmark: Landmark,
    /// Side.
    pub side: Side,
    /// Labels naming it, in order of preference.
    pub labels: &'static [&'static str],
}

/// A marker-set preset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Preset {
    /// Name, e.g. `"Plug-in Gait"`.
    pub name: &'static str,
    /// Landmarks.
    pub entries: &'static [PresetEntry],
}

const fn e(landmark: Landmark, side: Side, labels: &'static [&'static str]) -> PresetEntry {
    PresetEntry {
        landmark,
        side,
        labels,
    }
}

use Landmark as L;
use Side::{Centre as C, Left as Lf, Right as Rt};

const PIG_ENTRIES: &[PresetEntry] = &[
    e(L::Asis, Lf, &["LASI"]),
    e(L::Asis, Rt, &["RASI"]),
    e(L::Psis, Lf, &["LPSI"]),
    e(L::Psis, Rt, &["RPSI"]),
    e(L::Sacrum, C, &["SACR"]),
    e(L::Thigh, Lf, &["LTHI"]),
    e(L::Thigh, Rt, &["RTHI"]),
    e(L::Knee, Lf, &["LKNE"]),
    e(L::Knee, Rt, &["RKNE"]),
    e(L::Tibia, Lf, &["LTIB"]),
    e(L::Tibia, Rt, &["RTIB"]),
    e(L::Ankle, Lf, &["LANK"]),
    e(L::Ankle, Rt, &["RANK"]),
    e(L::Heel, Lf, &["LHEE"]),
    e(L::Heel, Rt, &["RHEE"]),
    e(L::Toe, Lf, &["LTOE"]),
    e(L::Toe, Rt, &["RTOE"]),
    e(L::Shoulder, Lf, &["LSHO"]),
    e(L::Shoulder, Rt, &["RSHO"]),
    e(L::Elbow, Lf, &["LELB"]),
    e(L::Elbow, Rt, &["RELB"]),
    e(L::Wrist, Lf, &["LWRA", "LWRB", "LWRI"]),
    e(L::Wrist, Rt, &["RWRA", "RWRB", "RWRI"]),
    e(L::Head, Lf, &["LFHD", "LBHD"]),
    e(L::Head, Rt, &["RFHD", "RBHD"]),
];

const HH_ENTRIES: &[PresetEntry] = &[
    e(L::Asis, Lf, &["LASI"]),
    e(L::Asis, Rt, &["RASI"]),
    e(L::Sacrum, C, &["VSAC", "SACR", "SACRUM"]),
    e(L::Thigh, Lf, &["LTHI"]),
    e(L::Thigh, Rt, &["RTHI"]),
    e(L::Knee, Lf, &["LKNE"]),
    e(L::Knee, Rt, &["RKNE"]),
    e(L::Tibia, Lf, &["LSHA", "LTIB"]),
    e(L::Tibia, Rt, &["RSHA", "RTIB"]),
    e(L::Ankle, Lf, &["LANK"]),
    e(L::Ankle, Rt, &["RANK"]),
    e(L::Heel, Lf, &["LHEE"]),
    e(L::Heel, Rt, &["RHEE"]),
    e(L::Toe, Lf, &["L.TO", "LTOE", "L.TOE"]),
    e(L::Toe, Rt, &["R.TO", "RTOE", "R.TOE"]),
    e(L::Shoulder, Lf, &["LSHO"]),
    e(L::Shoulder, Rt, &["RSHO"]),
    e(L::Elbow, Lf, &["LELB"]),
    e(L::Elbow, Rt, &["RELB"]),
    e(L::Wrist, Lf, &["LWRI"]),
    e(L::Wrist, Rt, &["RWRI"]),
    e(L::Head, C, &["THEA", "FHEA", "RHEA", "HEAD"]),
];

const CGM24_CENTRES: &[PresetEntry] = &[
    e(L::HipCentre, Lf, &["LHJC_CGM_2.4", "LHJC"]),
    e(L::HipCentre, Rt, &["RHJC_CGM_2.4", "RHJC"]),
    e(L::KneeCentre, Lf, &["LKJC_CGM_2.4", "LKJC"]),
    e(L::KneeCentre, Rt, &["RKJC_CGM_2.4", "RKJC"]),
    e(L::AnkleCentre, Lf, &["LAJC_CGM_2.4", "LAJC"]),
    e(L::AnkleCentre, Rt, &["RAJC_CGM_2.4", "RAJC"]),
];

const fn concat<const N: usize>(a: &[PresetEntry], b: &[PresetEntry]) -> [PresetEntry; N] {
    let mut out = [a[0]; N];
    let mut i = 0;
    while i < a.len() {
        out[i] = a[i];
        i += 1;
    }
    let mut j = 0;
    while j < b.len() {
        out[a.len() + j] = b[j];
        j += 1;
    }
    out
}

const CGM24_ENTRIES: [PresetEntry; PIG_ENTRIES.len() + CGM24_CENTRES.len()] =
    concat(PIG_ENTRIES, CGM24_CENTRES);

/// Vicon Plug-in Gait (full body).
pub const PLUG_IN_GAIT: Preset = Preset {
    name: "Plug-in Gait",
    entries: PIG_ENTRIES,
};

/// Helen Hayes (Motion Analysis' labels).
pub const HELEN_HAYES: Preset = Preset {
    name: "Helen Hayes",
    entries: HH_ENTRIES,
};

/// pyCGM2's CGM 2.4: the Plug-in Gait markers plus its virtual joint centres.
pub const CGM24: Preset = Preset {
    name: "CGM 2.4",
    entries: &CGM24_ENTRIES,
};

const CODA_ENTRIES: &[PresetEntry] = &[
    e(L::Asis, Lf, &["L.ASIS"]),
    e(L::Asis, Rt, &["R.ASIS"]),
    e(L::Psis, Lf, &["L.PSIS"]),
    e(L::Psis, Rt, &["R.PSIS"]),
    e(L::Knee, Lf, &["L.Knee"]),
    e(L::Knee, Rt, &["R.Knee"]),
    e(L::Ankle, Lf, &["L.Ankle"]),
    e(L::Ankle, Rt, &["R.Ankle"]),
    e(L::Heel, Lf, &["L.Heel"]),
    e(L::Heel, Rt, &["R.Heel"]),
    e(L::Toe, Lf, &["L.Toe"]),
    e(L::Toe, Rt, &["R.Toe"]),
    e(L::HipCentre, Lf, &["L.Hip"]),
    e(L::HipCentre, Rt, &["R.Hip"]),
];

const QUALISYS_ENTRIES: &[PresetEntry] = &[
    e(L::Asis, Lf, &["l_asis"]),
    e(L::Asis, Rt, &["r_asis"]),
    e(L::Sacrum, C, &["sacrum"]),
    e(L::Knee, Lf, &["l_knjntln"]),
    e(L::Knee, Rt, &["r_knjntln"]),
    e(L::Tibia, Lf, &["l_tubtib"]),
    e(L::Tibia, Rt, &["r_tubtib"]),
    e(L::Ankle, Lf, &["l_ankle"]),
    e(L::Ankle, Rt, &["r_ankle"]),
    e(L::Heel, Lf, &["l_heel"]),
    e(L::Heel, Rt, &["r_heel"]),
    e(L::Toe, Lf, &["l_toe"]),
    e(L::Toe, Rt, &["r_toe"]),
    e(L::Shoulder, Lf, &["l_shoulder"]),
    e(L::Shoulder, Rt, &["r_shoulder"]),
];

const PLANAR_ENTRIES: &[PresetEntry] = &[
    e(L::Shoulder, Rt, &["rib"]),
    e(L::HipCentre, Rt, &["hip"]),
    e(L::Knee, Rt, &["knee"]),
    e(L::Tibia, Rt, &["fibula"]),
    e(L::Ankle, Rt, &["ankle"]),
    e(L::Heel, Rt, &["heel"]),
    e(L::Toe, Rt, &["toe", "mt5"]),
];

/// The planar right-leg data sets: Winter's walk (rib, hip = greater trochanter, knee, fibula,
/// ankle, heel, mt5, toe) and the ISB running benchmark (hip, knee, ankle, toe joint points).
pub const PLANAR_RIGHT_LEG: Preset = Preset {
    name: "Winter/ISB planar right leg",
    entries: PLANAR_ENTRIES,
};

/// Codamotion's gait labels (as in the c3d.org Codamotion sample: `L.Heel`, `L.ASIS` ...).
pub const CODAMOTION: Preset = Preset {
    name: "Codamotion",
    entries: CODA_ENTRIES,
};

/// Qualisys' lower-body labels (as in the c3d.org Qualisys sample: `l_heel`, `r_asis` ...).
pub const QUALISYS: Preset = Preset {
    name: "Qualisys",
    entries: QUALISYS_ENTRIES,
};

/// Every preset, most specific first.
pub const PRESETS: [&Preset; 6] = [
    &CGM24,
    &PLUG_IN_GAIT,
    &HELEN_HAYES,
    &CODAMOTION,
    &QUALISYS,
    &PLANAR_RIGHT_LEG,
];

/// `label` without a subject prefix (`"A22:RKNE"` → `"RKNE"`).
pub fn strip_subject(label: &str) -> &str {
    label.rsplit_once(':').map_or(label, |(_, l)| l).trim()
}

/// How well a preset fits a file's labels.
#[derive(Debug, Clone, PartialEq)]
pub struct PresetFit {
    /// The preset.
    pub preset: &'static Preset,
    /// Landmarks of the preset found among the labels.
    pub found: usize,
    /// Landmarks of the preset.
    pub total: usize,
    /// Landmarks not found.
    pub missing: Vec<(Landmark, Side)>,
    /// Score used to rank presets: 1 per landmark found under its preferred (first) label,
    /// 0.5 per landmark found under an alternative label.
    pub score: f64,
}

impl Preset {
    /// The file label standing for `landmark` on `side`, as the file spells it (first
    /// preferred label present; the first occurrence if the file repeats it).
    pub fn resolve<'a>(&self, landmark: Landmark, side: Side, labels: &'a [String]) -> Option<&'a str> {
        let entry = self
            .entries
            .iter()
            .find(|e| e.landmark == landmark && e.side == side)?;
        entry.labels.iter().find_map(|want| {
            labels
                .iter()
                .find(|l| strip_subject(l).eq_ignore_ascii_case(want))
                .map(|l| l.as_str())
        })
    }

    /// Counts the preset's landmarks found among `labels`.
    pub fn fit(&'static self, labels: &[String]) -> PresetFit {
        let mut missing = Vec::new();
        let mut score = 0.0;
        for e in self.entries {
            match self.resolve(e.landmark, e.side, labels) {
                None => missing.push((e.landmark, e.side)),
                Some(l) => {
                    score += if strip_subject(l).eq_ignore_ascii_case(e.labels[0]) { 1.0 } else { 0.5 };
                }
            }
        }
        PresetFit {
            preset: self,
            found: self.entries.len() - missing.len(),
            total: self.entries.len(),
            missing,
            score,
        }
    }

    /// Heel, toe and ankle labels of one side (those present).
    pub fn foot_markers(&self, side: Side, labels: &[String]) -> FootMarkers {
        let get = |l| self.resolve(l, side, labels).map(str::to_string);
        FootMarkers {
            side,
            heel: get(Landmark::Heel),
            toe: get(Landmark::Toe),
            ankle: get(Landmark::Ankle),
        }
    }
}

/// The fits of every preset, best first (highest [`PresetFit::score`]; ties: the preset with
/// fewer landmarks, so Plug-in Gait before CGM 2.4 when no CGM joint centre is present).
/// Empty labels give fits with `found == 0`.
pub fn fit_presets(labels: &[String]) -> Vec<PresetFit> {
    let mut fits: Vec<PresetFit> = PRESETS.iter().map(|p| p.fit(labels)).collect();
    fits.sort_by(|a, b| b.score.total_cmp(&a.score).then(a.total.cmp(&b.total)));
    fits
}

/// The preset that fits best among those that find at least two of the heel, toe and ankle
/// markers of one side.
pub fn best_preset(labels: &[String]) -> Option<&'static Preset> {
    fit_presets(labels).into_iter().map(|f| f.preset).find(|p| {
        [Side::Left, Side::Right]
            .iter()
            .any(|&s| p.foot_markers(s, labels).count() >= 2)
    })
}

/// Labels of one foot's markers (any may be absent).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FootMarkers {
    /// Side.
    pub side: Side,
    /// Heel marker label.
    pub heel: Option<String>,
    /// Toe marker label.
    pub toe: Option<String>,
    /// Ankle (lateral malleolus) marker label.
    pub ankle: Option<String>,
}

impl FootMarkers {
    /// Given labels, in the order heel, toe, ankle.
    pub fn labels(&self) -> impl Iterator<Item = &str> {
        [&self.heel, &self.toe, &self.ankle]
            .into_iter()
            .filter_map(|l| l.as_deref())
    }

    /// Number of labels given.
    pub fn count(&self) -> usize {
        self.labels().count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(v: &[&str]) -> Vec<String> {
        v.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn resolves_with_prefix_and_case() {
        let l = labels(&["A22:lhee", "A22:LTOE", "LANK", "RHEE"]);
        assert_eq!(PLUG_IN_GAIT.resolve(Landmark::Heel, Side::Left, &l), Some("A22:lhee"));
        assert_eq!(PLUG_IN_GAIT.resolve(Landmark::Toe, Side::Right, &l), None);
        let f = PLUG_IN_GAIT.foot_markers(Side::Left, &l);
        assert_eq!(f.count(), 3);
    }

    #[test]
    fn helen_hayes_head_is_not_right_side() {
        let l = labels(&["THEA", "FHEA", "RHEA", "R.TO", "RHEE", "RANK", "L.TO", "LHEE"]);
        assert_eq!(HELEN_HAYES.resolve(Landmark::Head, Side::Right, &l), None);
        assert_eq!(HELEN_HAYES.resolve(Landmark::Head, Side::Centre, &l), Some("THEA"));
        assert_eq!(best_preset(&l), Some(&HELEN_HAYES));
    }

    #[test]
    fn cgm_preferred_when_joint_centres_present() {
        let mut l = labels(&["LHEE", "LTOE", "LANK", "RHEE", "RTOE", "RANK", "LASI", "RASI"]);
        assert_eq!(best_preset(&l).map(|p| p.name), Some("Plug-in Gait"));
        l.push("LHJC_CGM_2.4".into());
        assert_eq!(best_preset(&l).map(|p| p.name), Some("CGM 2.4"));
        assert_eq!(best_preset(&labels(&["X", "Y"])), None);
    }
}
