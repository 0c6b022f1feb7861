//! # myodyn-lab: data-level lab stages
//!
//! What a trial's data say about the lab, found before any model is built:
//!
//! * [`frame`]: the lab frame resolved from the data (vertical from the plates or markers,
//!   direction of progression from the markers), overridable by [`frame::AxisSpec`], and the
//!   rotation of markers and forces into the analysis frame (X forward, Y up, Z right);
//! * [`feet`]: force-plate contacts assigned to the left or right foot, and each foot's ground
//!   reaction summed over its plates;
//! * [`mass`]: the body mass stored in the file;
//! * [`presets`]: marker-set presets (Plug-in Gait, Helen Hayes, CGM 2.4 joint centres) as data;
//! * [`agreement`]: the metric that compares joint moments with Plug-in Gait's;
//! * [`checks`]: plausibility checks (segment lengths, rigid segments, time ranges, thresholds).
//!
//! Nothing here prints or panics on bad data: problems that still give a usable answer are
//! returned as [`LabWarning`]s, the others as [`LabError`]s; both name the check, the file, the
//! marker or column and the frames. Units are SI (m, N, N·m, s, kg) and angles radians unless a
//! name says `_deg`.
//!
//! # A trial, end to end
//! ```no_run
//! use myodyn_lab::{feet, frame, mass, plates, presets};
//! use myodyn_mocap::c3d::platform::PlatformOptions;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let c = myodyn_mocap::c3d::read("walk.c3d".as_ref())?;
//! let mut markers = c.to_marker_set()?;
//! let mut plates = plates::plates_from_c3d(&c, &PlatformOptions::default())?;
//! let preset = presets::best_preset(&markers.labels).ok_or("no marker-set preset fits")?;
//! let lab = frame::resolve_lab_frame(&markers, &plates, Some(preset), &frame::FrameOptions::default())?;
//! let feet = feet::assign_plates(
//!     &markers,
//!     &plates,
//!     &lab,
//!     &preset.foot_markers(presets::Side::Left, &markers.labels),
//!     &preset.foot_markers(presets::Side::Right, &markers.labels),
//!     &c.events,
//!     &feet::FeetOptions::default(),
//! )?;
//! let body = mass::body_mass_from_file(&c, Some(&feet));
//! for w in lab.warnings.iter().chain(&feet.warnings).chain(&body.warnings) {
//!     eprintln!("warning: {w}");
//! }
//! // Into the analysis frame (X forward, Y up, Z right), markers and forces together.
//! let mut left = feet.left_at_frames.clone();
//! left.rotate(&lab);
//! lab.rotate_trial(&mut markers, &mut plates);
//! # Ok(())
//! # }
//! ```
#![warn(missing_docs)]

pub mod agreement;
pub mod checks;
pub mod feet;
pub mod frame;
pub mod plates;
pub mod mass;
pub mod presets;
mod report;
pub(crate) mod vec3;

pub use report::{LabError, LabWarning};
