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
