//! `myodyn spatial STUDY.toml --out DIR`: seed-002 spatial natural-coordinate inverse dynamics
//! (crate `myodyn-natural3d`) from a study file.
//!
//! Two built-in models:
//!
//! * `builtin = "body44"`: the whole body (16 segments, 15 joints, 44 DOF) on a Helen Hayes
//!   full-body C3D trial with two force plates ([`myodyn_natural3d::jump::run_jump`]); the body
//!   mass is estimated by impulse–momentum unless `mass_kg` is given.
//! * `builtin = "body44_legs"`: the lower-limb part of body44 (pelvis, thighs, shanks, feet;
//!   18 DOF) on a TRC walking trial, a TRC static trial and OpenSim ground reactions (`.mot` + its
//!   ExternalLoads `.xml`) ([`myodyn_natural3d::body44::run_legs`]).
//!
//! Study file keys (paths relative to the study file; unknown keys are errors):
//!
//! ```toml
//! [model]
//! builtin = "body44"        # or "body44_legs"
//! mass_kg = 72.6            # kg; body44: optional (estimated), body44_legs: required
//! height_m = 1.8            # m; body44_legs only (where no marker gives a length)
//! [markers]
//! file = "trial.c3d"        # body44: .c3d; body44_legs: .trc
//! static = "static.trc"     # body44_legs only
//! cutoff_hz = 6.0           # Hz, zero-lag Butterworth, order 2 per pass (default 6)
//! vertical_axis = "y"       # body44_legs: "x" | "y" | "z" (default "y"); body44: only "z"
//! [forces]
//! plate_right_foot = 2      # body44: 1-based FORCE_PLATFORM index (required)
//! plate_left_foot = 1       # body44 (required)
//! offset_window_s = [0.70, 1.18]  # body44: flight phase, plate offsets removed (required)
//! file = "grf.mot"          # body44_legs (required)
//! loads = "grf.xml"         # body44_legs: OpenSim ExternalLoads (required)
//! cutoff_hz = 6.0           # Hz (default 6)
//! contact_threshold_n = 20.0  # N (default 20)
//! ```
//!
//! Outputs are written into a staging folder inside `DIR` and moved into `DIR` only when every
//! file has been written, so a failed run leaves `DIR` as it was.

use anyhow::{anyhow, bail, Context, Result};
use myodyn_natural3d::body44::{self, LegsOptions, Subject};
use myodyn_natural3d::jump::{self, JumpOptions};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// Which built-in spatial model a study uses.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Builtin {
    /// Whole body, 16 segments, 44 DOF, full-body C3D with two force plates.
    Body44,
    /// Lower-limb part of body44 (7 bodies, 18 DOF), TRC markers + OpenSim ground reactions.
    Body44Legs,
}

/// `[model]` of a spatial study.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// The built-in model.
    pub builtin: Builtin,
    /// Body mass (kg).
    pub mass_kg: Option<f64>,
    /// Body height (m).
    pub height_m: Option<f64>,
}

/// `[markers]` of a spatial study.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MarkersSection {
    /// The trial's marker file (relative to the study file).
    pub file: PathBuf,
    /// Static (standing) trial (relative to the study file); body44_legs only.
    #[serde(rename = "static")]
    pub static_file: Option<PathBuf>,
    /// Marker low-pass cut-off (Hz).
    pub cutoff_hz: Option<f64>,
    /// Vertical axis of the data's ground frame: "x", "y" or "z".
    pub vertical_axis: Option<String>,
}

/// `[forces]` of a spatial study.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ForcesSection {
    /// 1-based force-platform index under the right foot (body44).
    pub plate_right_foot: Option<usize>,
    /// 1-based force-platform index under the left foot (body44).
    pub plate_left_foot: Option<usize>,
    /// Plate offset window `[start, end]` (s, file time; body44).
    pub offset_window_s: Option<[f64; 2]>,
    /// Ground-reaction low-pass cut-off (Hz).
    pub cutoff_hz: Option<f64>,
    /// Vertical force (N) above which a foot is loaded.
    pub contact_threshold_n: Option<f64>,
    /// Ground-reaction data file (.mot; body44_legs), relative to the study file.
    pub file: Option<PathBuf>,
    /// OpenSim ExternalLoads file (.xml; body44_legs), relative to the study file.
    pub loads: Option<PathBuf>,
}

/// A spatial study file as written.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpatialStudy {
    /// `[model]`.
    pub model: ModelSection,
    /// `[markers]`.
    pub markers: MarkersSection,
    /// `[forces]`.
    pub forces: ForcesSection,
}

/// A validated spatial study, paths resolved against the study file's folder.
#[derive(Debug, Clone, PartialEq)]
pub enum SpatialPlan {
    /// Whole-body jump: the C3D file and the options of [`jump::run_jump`].
    Body44 {
        /// The C3D trial.
        c3d: PathBuf,
        /// Options (plates 0-based inside).
        opts: JumpOptions,
    },
    /// Lower limbs: the inputs and options of [`body44::run_legs`].
    Body44Legs {
        /// Trial markers (.trc).
        walk: PathBuf,
        /// Static trial markers (.trc).
        static_trial: PathBuf,
        /// Ground-reaction data (.mot).
        grf: PathBuf,
        /// OpenSim ExternalLoads (.xml).
        loads: PathBuf,
        /// Mass (kg) and height (m).
        subject: Subject,
        /// Options.
        opts: LegsOptions,
    },
}

fn positive(study: &Path, key: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        bail!(
            "{}: {key} = {v}: expected a finite number > 0",
            study.display()
        )
    }
}

fn non_negative(study: &Path, key: &str, v: f64) -> Result<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        bail!(
            "{}: {key} = {v}: expected a finite number >= 0",
            study.display()
        )
    }
}

fn not_for(study: &Path, key: &str, present: bool, model: &str, why: &str) -> Result<()> {
    if present {
        bail!(
            "{}: {key} is not used by builtin = \"{model}\" ({why}); remove it",
            study.display()
        )
    }
    Ok(())
}

fn need<T>(study: &Path, key: &str, v: Option<T>, model: &str) -> Result<T> {
    v.ok_or_else(|| {
        anyhow!(
            "{}: {key} is required for builtin = \"{model}\"",
            study.display()
        )
    })
}

impl SpatialStudy {
    /// Parse a study file's text (`study` names it in messages).
    ///
    /// # Errors
    /// TOML syntax, unknown keys (named, with line and column), wrong types.
    pub fn parse(text: &str, study: &Path) -> Result<Self> {
        toml::from_str(text).map_err(|e| anyhow!("{}: {e}", study.display()))
    }

    /// Read and parse a study file.
    ///
    /// # Errors
    /// Unreadable file, or see [`SpatialStudy::parse`].
    pub fn load(study: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(study)
            .with_context(|| format!("reading study file {}", study.display()))?;
        Self::parse(&text, study)
    }

    /// Check the keys that apply to the chosen model and resolve paths against `base` (the
    /// study file's folder). `study` names the file in messages.
    ///
    /// # Errors
    /// A key missing for, or not used by, the chosen model; a non-positive cut-off, mass or
    /// height; a plate index of 0 or both feet on one plate; an empty offset window; an unknown
    /// vertical axis.
    pub fn plan(&self, study: &Path, base: &Path) -> Result<SpatialPlan> {
        let m = &self.model;
        let mk = &self.markers;
        let f = &self.forces;
        let marker_cutoff = positive(study, "markers.cutoff_hz", mk.cutoff_hz.unwrap_or(6.0))?;
        let grf_cutoff = positive(study, "forces.cutoff_hz", f.cutoff_hz.unwrap_or(6.0))?;
        let threshold = non_negative(
            study,
            "forces.contact_threshold_n",
            f.contact_threshold_n.unwrap_or(20.0),
        )?;
        match m.builtin {
            Builtin::Body44 => {
                let name = "body44";
                not_for(
                    study,
                    "model.height_m",
                    m.height_m.is_some(),
                    name,
                    "the segment lengths come from the markers",
                )?;
                not_for(
                    study,
                    "markers.static",
                    mk.static_file.is_some(),
                    name,
                    "the trial itself calibrates the segments",
                )?;
                not_for(
                    study,
                    "forces.file",
                    f.file.is_some(),
                    name,
                    "the plates are read from the C3D file",
                )?;
                not_for(
                    study,
                    "forces.loads",
                    f.loads.is_some(),
                    name,
                    "the plates are read from the C3D file",
                )?;
                if let Some(v) = &mk.vertical_axis {
                    if v != "z" {
                        bail!(
                            "{}: markers.vertical_axis = {v:?}: builtin = \"body44\" reads C3D lab axes x right, y forward, z up; expected \"z\"",
                            study.display()
                        );
                    }
                }
                let mass = m
                    .mass_kg
                    .map(|v| positive(study, "model.mass_kg", v))
                    .transpose()?;
                let r = need(study, "forces.plate_right_foot", f.plate_right_foot, name)?;
                let l = need(study, "forces.plate_left_foot", f.plate_left_foot, name)?;
                if r == 0 || l == 0 {
                    bail!("{}: forces.plate_right_foot / plate_left_foot are 1-based; got {r} and {l}", study.display());
                }
                if r == l {
                    bail!("{}: forces.plate_right_foot and plate_left_foot are both plate {r}; expected two plates", study.display());
                }
                let [a, b] = need(study, "forces.offset_window_s", f.offset_window_s, name)?;
                if !(a.is_finite() && b.is_finite() && a < b) {
                    bail!("{}: forces.offset_window_s = [{a}, {b}]: expected [start, end] with start < end (s)", study.display());
                }
                let opts = JumpOptions {
                    mass_kg: mass,
                    marker_cutoff_hz: marker_cutoff,
                    grf_cutoff_hz: grf_cutoff,
                    contact_threshold_n: threshold,
                    offset_window_s: (a, b),
                    plate_of_foot: [r - 1, l - 1],
                    ..JumpOptions::default()
                };
                Ok(SpatialPlan::Body44 {
                    c3d: base.join(&mk.file),
                    opts,
                })
            }
            Builtin::Body44Legs => {
                let name = "body44_legs";
                let plates = "the ground reactions come from forces.file and forces.loads";
                not_for(
                    study,
                    "forces.plate_right_foot",
                    f.plate_right_foot.is_some(),
                    name,
                    plates,
                )?;
                not_for(
                    study,
                    "forces.plate_left_foot",
                    f.plate_left_foot.is_some(),
                    name,
                    plates,
                )?;
                not_for(
                    study,
                    "forces.offset_window_s",
                    f.offset_window_s.is_some(),
                    name,
                    plates,
                )?;
                let mass = positive(
                    study,
                    "model.mass_kg",
                    need(study, "model.mass_kg", m.mass_kg, name)?,
                )?;
                let height = positive(
                    study,
                    "model.height_m",
                    need(study, "model.height_m", m.height_m, name)?,
                )?;
                let vertical_axis = match mk.vertical_axis.as_deref().unwrap_or("y") {
                    "x" => 0,
                    "y" => 1,
                    "z" => 2,
                    other => bail!(
                        "{}: markers.vertical_axis = {other:?}: expected \"x\", \"y\" or \"z\"",
                        study.display()
                    ),
                };
                let static_trial = need(study, "markers.static", mk.static_file.as_ref(), name)?;
                let grf = need(study, "forces.file", f.file.as_ref(), name)?;
                let loads = need(study, "forces.loads", f.loads.as_ref(), name)?;
                let opts = LegsOptions {
                    marker_cutoff_hz: marker_cutoff,
                    grf_cutoff_hz: grf_cutoff,
                    contact_threshold_n: threshold,
                    vertical_axis,
                    ..LegsOptions::default()
                };
                Ok(SpatialPlan::Body44Legs {
                    walk: base.join(&mk.file),
                    static_trial: base.join(static_trial),
                    grf: base.join(grf),
                    loads: base.join(loads),
                    subject: Subject {
                        mass_kg: mass,
                        height_m: height,
                    },
                    opts,
                })
            }
        }
    }
}

fn read_trc(p: &Path) -> Result<myodyn_mocap::MarkerSet> {
    let is_trc = p
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("trc"));
    if !is_trc {
        bail!(
            "{}: expected a .trc marker file for builtin = \"body44_legs\"",
            p.display()
        );
    }
    myodyn_mocap::trc::read(p).map_err(|e| anyhow!("{e}"))
}

/// Removes the staging folder unless disarmed (also on panic).
struct Staging(PathBuf);

impl Drop for Staging {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Run `write` into a fresh staging folder inside `out`, then move every file it wrote into
/// `out`. On error nothing is moved and the staging folder is removed.
fn write_all_or_nothing(
    out: &Path,
    write: impl FnOnce(&Path) -> Result<()>,
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output folder {}", out.display()))?;
    let dir = out.join(format!(".myodyn-spatial-staging-{}", std::process::id()));
    if dir.exists() {
        std::fs::remove_dir_all(&dir)
            .with_context(|| format!("removing stale {}", dir.display()))?;
    }
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let staging = Staging(dir);
    write(&staging.0)?;
    let mut names = Vec::new();
    for e in
        std::fs::read_dir(&staging.0).with_context(|| format!("listing {}", staging.0.display()))?
    {
        let e = e.with_context(|| format!("listing {}", staging.0.display()))?;
        names.push(e.file_name());
    }
    names.sort();
    let mut written = Vec::with_capacity(names.len());
    for n in names {
        let to = out.join(&n);
        std::fs::rename(staging.0.join(&n), &to)
            .with_context(|| format!("moving output into {}", to.display()))?;
        written.push(to);
    }
    Ok(written)
}

/// Runs a spatial study and writes its outputs into `out`; returns a short report (text).
///
/// Outputs: `joint_moments.csv` (N·m; net moment of the proximal on the distal segment, as the
/// generalised force of each joint angle: + flexion, adduction, internal rotation, ankle
/// dorsiflexion and inversion, on either side), `joint_moments_per_kg.csv`,
/// `joint_reactions.csv` (N, force on the distal segment, ground axes), `joint_reactions_per_bw.csv`,
/// `joint_angles.csv` (deg, same signs), `summary.json` (`segment_length_variation_m {before,
/// after}`, mass); body44 adds `torques_lower_limb_per_kg.svg` and `torques_upper_body_per_kg.svg`.
///
/// # Errors
/// The study file (see [`SpatialStudy::plan`]), unreadable inputs, failures of the pipeline
/// (missing markers, gaps, singular frames), output I/O.
pub fn spatial_command(study: &Path, out: &Path) -> Result<String> {
    let s = SpatialStudy::load(study)?;
    let base = study.parent().unwrap_or_else(|| Path::new("."));
    let plan = s.plan(study, base)?;
    let ctx = || format!("spatial study {}", study.display());
    let mut txt;
    let files = match &plan {
        SpatialPlan::Body44 { c3d, opts } => {
            let r = jump::run_jump(c3d, opts).with_context(ctx)?;
            txt = format!(
                "body44 (16 segments, 44 DOF) on {}: {} frames, mass {:.2} kg ({}), take-off {:.4} s, landing {:.4} s\n  segment length variation: markers {:.4e} m, model {:.3e} m\n",
                c3d.display(),
                r.time.len(),
                r.mass_kg,
                r.mass_source,
                r.take_off_landing_s.0,
                r.take_off_landing_s.1,
                r.length_variation_before,
                r.length_variation_after,
            );
            write_all_or_nothing(out, |d| {
                jump::write_outputs(&r, d).map_err(|e| anyhow!("{e}"))
            })?
        }
        SpatialPlan::Body44Legs {
            walk,
            static_trial,
            grf,
            loads,
            subject,
            opts,
        } => {
            let w = read_trc(walk).with_context(ctx)?;
            let st = read_trc(static_trial).with_context(ctx)?;
            let forces = body44::foot_forces_from_external_loads(loads, grf)
                .map_err(|e| anyhow!("{e}"))
                .with_context(ctx)?;
            let r = body44::run_legs(&w, &st, &forces, *subject, opts)
                .map_err(|e| anyhow!("{e}"))
                .with_context(ctx)?;
            txt = format!(
                "body44 lower limbs (7 bodies, 18 DOF) on {}: {} frames, mass {:.2} kg\n  segment length variation: markers {:.4e} m, model {:.3e} m; landmark RMS {:.4} m\n",
                walk.display(),
                r.time.len(),
                r.mass_kg,
                r.length_variation_before,
                r.length_variation_after,
                r.landmark_rms_m,
            );
            write_all_or_nothing(out, |d| {
                body44::write_outputs(&r, d).map_err(|e| anyhow!("{e}"))
            })?
        }
    };
    for f in files {
        txt.push_str(&format!("  wrote {}\n", f.display()));
    }
    Ok(txt)
}

#[cfg(test)]
mod tests {
    use super::*;

    const JUMP: &str = r#"
[model]
builtin = "body44"
[markers]
file = "j.c3d"
cutoff_hz = 6.0
[forces]
plate_right_foot = 2
plate_left_foot = 1
offset_window_s = [0.70, 1.18]
"#;

    #[test]
    fn jump_study_maps_to_options() {
        let p = Path::new("s/study.toml");
        let s = SpatialStudy::parse(JUMP, p).unwrap();
        match s.plan(p, Path::new("s")).unwrap() {
            SpatialPlan::Body44 { c3d, opts } => {
                assert_eq!(c3d, Path::new("s/j.c3d"));
                assert_eq!(opts.plate_of_foot, [1, 0]);
                assert_eq!(opts.mass_kg, None);
                assert_eq!(opts.offset_window_s, (0.70, 1.18));
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn unknown_and_misplaced_keys_are_named() {
        let p = Path::new("study.toml");
        let e =
            SpatialStudy::parse(&JUMP.replace("cutoff_hz = 6.0", "cutof_hz = 6.0"), p).unwrap_err();
        assert!(format!("{e}").contains("cutof_hz"), "{e}");
        let s = SpatialStudy::parse(
            &JUMP.replace("[markers]", "[markers]\nstatic = \"x.trc\""),
            p,
        )
        .unwrap();
        let e = s.plan(p, Path::new(".")).unwrap_err();
        assert!(format!("{e}").contains("markers.static"), "{e}");
        let s = SpatialStudy::parse(
            &JUMP.replace("plate_left_foot = 1", "plate_left_foot = 2"),
            p,
        )
        .unwrap();
        assert!(s.plan(p, Path::new(".")).is_err());
        let s = SpatialStudy::parse(
            &JUMP.replace(
                "builtin = \"body44\"",
                "builtin = \"body44_legs\"\nmass_kg = 70.0\nheight_m = 1.8",
            ),
            p,
        )
        .unwrap();
        let e = s.plan(p, Path::new(".")).unwrap_err();
        assert!(format!("{e}").contains("forces.plate_right_foot"), "{e}");
    }
}
