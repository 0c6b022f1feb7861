//! OpenSim ExternalLoads `.xml` files: which body each ground reaction acts on and which
//! columns of the `.mot` data file hold its force, point of application and torque.
//!
//! An `ExternalForce` with `force_identifier` `ground_force_v` takes its force from the
//! columns `ground_force_vx`, `ground_force_vy`, `ground_force_vz` (OpenSim appends x, y, z
//! to the identifiers); likewise for `point_identifier` and `torque_identifier`.

use crate::error::{MocapError, Result};
use crate::sto::Storage;
use std::path::{Path, PathBuf};

/// One `ExternalForce` element.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForce {
    /// `name` attribute (e.g. `"right"`).
    pub name: String,
    /// `isDisabled` (false if absent).
    pub is_disabled: bool,
    /// Body the force acts on (e.g. `"calcn_r"`).
    pub applied_to_body: String,
    /// Frame the force is expressed in (`"ground"` if absent).
    pub force_expressed_in_body: String,
    /// Frame the point is expressed in (`"ground"` if absent).
    pub point_expressed_in_body: String,
    /// Column prefix of the force (x, y, z appended).
    pub force_identifier: String,
    /// Column prefix of the point of application, if any.
    pub point_identifier: Option<String>,
    /// Column prefix of the torque, if any.
    pub torque_identifier: Option<String>,
    /// `data_source_name` as written.
    pub data_source_name: String,
    /// 1-based line of the element in the XML file.
    pub line: usize,
}

/// Column indices (into [`Storage::columns`]) of one external force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ForceColumns {
    /// Force x, y, z.
    pub force: [usize; 3],
    /// Point x, y, z.
    pub point: Option<[usize; 3]>,
    /// Torque x, y, z.
    pub torque: Option<[usize; 3]>,
}

/// An ExternalLoads document.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoads {
    /// The XML file.
    pub source: PathBuf,
    /// `name` attribute of `ExternalLoads`.
    pub name: String,
    /// `datafile` (relative to the XML file's directory unless absolute), if given.
    pub datafile: Option<String>,
    /// `external_loads_model_kinematics_file`, if given.
    pub model_kinematics_file: Option<String>,
    /// `lowpass_cutoff_frequency_for_load_kinematics` in Hz, if given (negative: none).
    pub lowpass_cutoff_hz: Option<f64>,
    /// The forces, in file order.
    pub forces: Vec<ExternalForce>,
}

fn xyz(prefix: &str) -> [String; 3] {
    ["x", "y", "z"].map(|a| format!("{prefix}{a}"))
}

impl ExternalForce {
    /// Names of the force columns (`<force_identifier>x`, `y`, `z`).
    pub fn force_columns(&self) -> [String; 3] {
        xyz(&self.force_identifier)
    }
    /// Names of the point columns.
    pub fn point_columns(&self) -> Option<[String; 3]> {
        self.point_identifier.as_deref().map(xyz)
    }
    /// Names of the torque columns.
    pub fn torque_columns(&self) -> Option<[String; 3]> {
        self.torque_identifier.as_deref().map(xyz)
    }
}

impl ExternalLoads {
    /// Path of the data file, resolved against the XML file's directory.
    pub fn datafile_path(&self) -> Option<PathBuf> {
        let d = self.datafile.as_ref()?;
        let p = Path::new(d);
        Some(if p.is_absolute() {
            p.to_path_buf()
        } else {
            self.source.parent().unwrap_or(Path::new(".")).join(p)
        })
    }

    /// Finds the columns of every force in `data`. The error names the force, its line in
    /// the XML file and the missing column, and lists the columns the data file has.
    pub fn resolve(&self, data: &Storage) -> Result<Vec<ForceColumns>> {
        let find = |f: &ExternalForce, names: [String; 3]| -> Result<[usize; 3]> {
            let mut out = [0; 3];
            for (o, n) in out.iter_mut().zip(&names) {
                *o = data.index_of(n).ok_or_else(|| {
                    MocapError::line(&self.source, f.line, format!(
                        "external force '{}' needs column '{n}', which {} does not have; it has: {}",
                        f.name,
                        data.source.display(),
                        data.labels.join(", ")
                    ))
                })?;
            }
            Ok(out)
        };
        self.forces
            .iter()
            .map(|f| {
                Ok(ForceColumns {
                    force: find(f, f.force_columns())?,
                    point: f.point_columns().map(|c| find(f, c)).transpose()?,
                    torque: f.torque_columns().map(|c| find(f, c)).transpose()?,
                })
            })
            .collect()
    }
}

/// Reads an ExternalLoads XML file (OpenSim 3 and 4 layouts).
pub fn read(path: &Path) -> Result<ExternalLoads> {
    let text = crate::textio::read_text(path)?;
    parse(path, &text)
}

/// Parses ExternalLoads XML text (`path` for messages only).
pub fn parse(path: &Path, text: &str) -> Result<ExternalLoads> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        MocapError::line(path, pos.row as usize, format!("malformed XML: {e}"))
    })?;
    let line_of = |n: roxmltree::Node| doc.text_pos_at(n.range().start).row as usize;
    let root = doc
        .descendants()
        .find(|n| n.has_tag_name("ExternalLoads"))
        .ok_or_else(|| {
            MocapError::file(
                path,
                "no <ExternalLoads> element: expected an OpenSim ExternalLoads file",
            )
        })?;
    let child_text = |n: roxmltree::Node, tag: &str| -> Option<String> {
        n.children()
            .find(|c| c.has_tag_name(tag))
            .map(|c| c.text().unwrap_or("").trim().to_string())
    };
    let non_empty = |s: Option<String>| s.filter(|v| !v.is_empty() && v != "Unassigned");
    let mut forces = Vec::new();
    for f in root
        .descendants()
        .filter(|n| n.has_tag_name("ExternalForce"))
    {
        let line = line_of(f);
        let name = f.attribute("name").unwrap_or("").to_string();
        let is_disabled = match child_text(f, "isDisabled").as_deref() {
            None | Some("false") | Some("0") | Some("") => false,
            Some("true") | Some("1") => true,
            Some(other) => return Err(MocapError::line(
                path,
                line,
                format!(
                    "external force '{name}': isDisabled must be true or false, found '{other}'"
                ),
            )),
        };
        let applied_to_body = non_empty(child_text(f, "applied_to_body")).ok_or_else(|| {
            MocapError::line(
                path,
                line,
                format!("external force '{name}': expected <applied_to_body> naming a body"),
            )
        })?;
        let force_identifier = non_empty(child_text(f, "force_identifier")).ok_or_else(|| {
            MocapError::line(
                path,
                line,
                format!(
                    "external force '{name}': expected <force_identifier> naming the force columns"
                ),
            )
        })?;
        forces.push(ExternalForce {
            name,
            is_disabled,
            applied_to_body,
            force_expressed_in_body: non_empty(child_text(f, "force_expressed_in_body"))
                .unwrap_or_else(|| "ground".into()),
            point_expressed_in_body: non_empty(child_text(f, "point_expressed_in_body"))
                .unwrap_or_else(|| "ground".into()),
            force_identifier,
            point_identifier: non_empty(child_text(f, "point_identifier")),
            torque_identifier: non_empty(child_text(f, "torque_identifier")),
            data_source_name: child_text(f, "data_source_name").unwrap_or_default(),
            line,
        });
    }
    let lowpass_cutoff_hz = match child_text(root, "lowpass_cutoff_frequency_for_load_kinematics") {
        None => None,
        Some(s) if s.is_empty() => None,
        Some(s) => Some(s.parse::<f64>().map_err(|_| {
            let n = root
                .children()
                .find(|c| c.has_tag_name("lowpass_cutoff_frequency_for_load_kinematics"))
                .unwrap_or(root);
            MocapError::line(
                path,
                line_of(n),
                format!("expected a frequency in Hz, found '{s}'"),
            )
        })?),
    };
    Ok(ExternalLoads {
        source: path.to_path_buf(),
        name: root.attribute("name").unwrap_or("").to_string(),
        datafile: non_empty(child_text(root, "datafile")),
        model_kinematics_file: non_empty(child_text(root, "external_loads_model_kinematics_file")),
        lowpass_cutoff_hz,
        forces,
    })
}
