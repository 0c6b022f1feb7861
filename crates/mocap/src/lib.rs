//! # myodyn-mocap: lab file formats
//!
//! Readers and writers for the files a motion-capture lab produces, converted to SI units:
//!
//! * [`trc`]: TRC marker trajectories → [`markers::MarkerSet`] (metres);
//! * [`sto`]: OpenSim `.mot` / `.sto` storage → [`sto::Storage`];
//! * [`csv_table`]: CSV tables with a time column → [`sto::Storage`].
//!
//! Every failure is a [`error::MocapError`] naming the file, the location (line and column,
//! frame, byte offset) and what was expected. Readers never panic on bad input. Writers write
//! to a temporary file in the destination directory and rename it, so an output file is either
//! complete or absent, and read → write → read reproduces the data bit for bit (numbers are
//! written in the shortest decimal form that parses back to the same double; unit conversion
//! mm/cm ↔ m is done on the decimal exponent, not by binary multiplication).
#![warn(missing_docs)]

pub mod c3d;
pub mod columns;
pub mod csv_table;
pub mod error;
pub mod external_loads;
pub mod markers;
pub mod sto;
pub(crate) mod textio;
pub mod trc;

pub use error::{Location, MocapError};
pub use markers::MarkerSet;
pub use sto::Storage;
